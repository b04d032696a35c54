// A hand-driven clock for CoreLoop in Node tests: `advance` fires the due timers in time order.
export class ManualClock {
  t = 0;
  timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];
  now = (): number => this.t;
  every = (ms: number, fn: () => void): (() => void) => {
    const timer = { every: ms, next: this.t + ms, fn, on: true };
    this.timers.push(timer);
    return () => void (timer.on = false);
  };
  advance(ms: number): void {
    const end = this.t + ms;
    for (;;) {
      const due = this.timers.filter((x) => x.on && x.next <= end).sort((a, b) => a.next - b.next)[0];
      if (!due) break;
      this.t = due.next;
      due.next += due.every;
      due.fn();
    }
    this.t = end;
  }
}
