// The plots' memory: a fixed-size ring of sample times (Float64Array) and one Float32Array per signal,
// all sharing the ring's slots, so 30 minutes at the sensor stream's 66 Hz take a bounded, known amount
// of memory whatever runs for how long. The oldest sample is overwritten by the newest.

/** 30 min at one sensor frame every 15 ms (the stream rate, 66.7 Hz), rounded up. */
export const SERIES_CAPACITY = 120_000;

export class SeriesStore {
  readonly capacity: number;
  private readonly times_ms: Float64Array;
  private readonly values = new Map<string, Float32Array>();
  /** The slot the next sample goes into. */
  private head = 0;
  private size = 0;
  /** Counts `clear`s, so a cache of derived figures knows the samples it summed are gone. */
  private clears = 0;

  constructor(capacity = SERIES_CAPACITY) {
    if (!Number.isInteger(capacity) || capacity < 2) throw new RangeError(`series capacity ${capacity} must be an integer ≥ 2`);
    this.capacity = capacity;
    this.times_ms = new Float64Array(capacity);
  }

  /** Samples held (at most `capacity`). */
  get length(): number {
    return this.size;
  }

  /** The signals seen so far, in the order they first appeared. */
  signals(): string[] {
    return [...this.values.keys()];
  }

  has(key: string): boolean {
    return this.values.has(key);
  }

  /**
   * One sample: the signals it names get their value, every other signal a gap (NaN). Times must not go
   * backwards; a time before the newest sample means a new recording (a new Core), so the ring is cleared.
   */
  push(time_ms: number, sample: Readonly<Record<string, number>>): void {
    if (!Number.isFinite(time_ms)) throw new RangeError(`sample time ${time_ms} ms is not a finite number`);
    if (this.size > 0 && time_ms < this.timeAt(this.size - 1)) this.clear();
    const slot = this.head;
    this.times_ms[slot] = time_ms;
    for (const [key, arr] of this.values) arr[slot] = key in sample ? (sample[key] as number) : NaN;
    for (const key in sample) {
      if (this.values.has(key)) continue;
      const arr = new Float32Array(this.capacity).fill(NaN);
      arr[slot] = sample[key] as number;
      this.values.set(key, arr);
    }
    this.head = (slot + 1) % this.capacity;
    if (this.size < this.capacity) this.size += 1;
  }

  /** Changes whenever the held samples are replaced wholesale (a clear); a cache keyed on it stays true. */
  get epoch(): number {
    return this.clears;
  }

  /** Forgets every sample and signal. */
  clear(): void {
    this.clears += 1;
    this.values.clear();
    this.head = 0;
    this.size = 0;
  }

  /** The ring slot of the i-th oldest sample (0 = oldest). */
  private slot(i: number): number {
    return (this.head - this.size + i + this.capacity) % this.capacity;
  }

  timeAt(i: number): number {
    return this.times_ms[this.slot(i)]!;
  }

  /** The value of `key` in the i-th oldest sample; NaN for a gap or an unknown signal. */
  valueAt(key: string, i: number): number {
    const arr = this.values.get(key);
    return arr ? arr[this.slot(i)]! : NaN;
  }

  /** The first sample index whose time is ≥ `time_ms` (`length` if none): times are sorted. */
  lowerBound(time_ms: number): number {
    let lo = 0;
    let hi = this.size;
    while (lo < hi) {
      const mid = (lo + hi) >>> 1;
      if (this.timeAt(mid) < time_ms) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  /** The first sample index whose time is > `time_ms`. */
  upperBound(time_ms: number): number {
    let lo = 0;
    let hi = this.size;
    while (lo < hi) {
      const mid = (lo + hi) >>> 1;
      if (this.timeAt(mid) <= time_ms) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  /**
   * Copies samples [from, to) of `key` into `out` (gaps stay NaN): two straight runs of the ring at
   * most, for the decimation loop to read without per-sample modulo.
   */
  copyValues(key: string, from: number, to: number, out: Float32Array): void {
    copyRing(this.values.get(key), this.slot(from), to - from, this.capacity, out);
  }

  copyTimes(from: number, to: number, out: Float64Array): void {
    copyRing(this.times_ms, this.slot(from), to - from, this.capacity, out);
  }
}

function copyRing<T extends Float32Array | Float64Array>(src: T | undefined, start: number, n: number, cap: number, out: T): void {
  if (!src) {
    out.fill(NaN, 0, n);
    return;
  }
  const first = Math.min(n, cap - start);
  out.set(src.subarray(start, start + first), 0);
  if (first < n) out.set(src.subarray(0, n - first), first);
}
