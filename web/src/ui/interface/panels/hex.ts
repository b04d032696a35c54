// Pure helpers of the Serial Port panel: hex rows and byte rates over a sliding window.

export function hexRows(bytes: ArrayLike<number>, perRow = 16): string[] {
  const rows: string[] = [];
  for (let i = 0; i < bytes.length; i += perRow) {
    let row = '';
    for (let j = i; j < Math.min(i + perRow, bytes.length); j++) {
      row += (j > i ? ' ' : '') + bytes[j]!.toString(16).padStart(2, '0');
    }
    rows.push(row);
  }
  return rows;
}

/** Bytes per second over the last `window_ms`, from (time, running total) samples. */
export class ByteRate {
  private samples: [number, number][] = [];

  constructor(private readonly window_ms = 2000) {}

  add(now_ms: number, total_bytes: number): void {
    this.samples.push([now_ms, total_bytes]);
    while (this.samples.length > 2 && now_ms - this.samples[1]![0] >= this.window_ms) this.samples.shift();
  }

  perSecond(): number {
    if (this.samples.length < 2) return 0;
    const [t0, b0] = this.samples[0]!;
    const [t1, b1] = this.samples[this.samples.length - 1]!;
    return t1 > t0 ? ((b1 - b0) * 1000) / (t1 - t0) : 0;
  }
}
