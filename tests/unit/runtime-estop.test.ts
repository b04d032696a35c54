// The E-STOP's bytes bypass queued writes: with the link stuck on a slow write and drive commands
// waiting behind it, the stop is written at once and the waiting drive commands are never sent after it.
import { describe, expect, it } from 'vitest';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import type { Transport } from '../../web/src/transport/transport';
import { ManualClock, ScriptedCore } from './loop-fixtures';

class StuckTransport implements Transport {
  written: number[][] = [];
  private release: (() => void) | null = null;
  stuck = false;
  async open(): Promise<void> {}
  write(bytes: Uint8Array): Promise<void> {
    this.written.push([...bytes]);
    if (!this.stuck) return Promise.resolve();
    return new Promise((resolve) => (this.release = resolve));
  }
  unstick(): void {
    this.stuck = false;
    this.release?.();
  }
  onBytes(): void {}
  onDisconnect(): void {}
  async close(): Promise<void> {}
}

const flush = () => new Promise((r) => setTimeout(r, 0));

describe('emergency stop on a slow link', () => {
  it('is written before the queued drive commands, which are then dropped', async () => {
    const core = new ScriptedCore();
    core.emergencyStop = () => {
      core.estop = true;
      return Uint8Array.of(145, 0, 0, 0, 0);
    };
    const t = new StuckTransport();
    const loop = new CoreLoop(core, t, new ManualClock(), () => undefined);
    await loop.start();
    await flush();
    t.stuck = true;
    t.written.length = 0;
    // Three drive commands: the first write hangs, two wait behind it.
    for (const y of [0.5, 0.8, 1]) loop.command((c) => (c.setJoystick(0, y), Uint8Array.of(145, 0, 100, 0, 100 + y * 10)));
    await flush();
    expect(t.written.length).toBe(1); // only the first is on the wire, the rest queue
    loop.command((c) => c.emergencyStop() as Uint8Array, { urgent: true });
    await flush();
    expect(t.written.at(-1)).toEqual([145, 0, 0, 0, 0]); // the stop went out while the link was stuck
    t.unstick();
    for (let i = 0; i < 5; i++) await flush();
    const afterStop = t.written.slice(t.written.findIndex((w) => w.join() === '145,0,0,0,0') + 1);
    expect(afterStop.filter((w) => w[0] === 145 && w.slice(1).some((b) => b !== 0))).toEqual([]);
  });
});
