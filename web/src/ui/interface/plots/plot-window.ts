// What the plot shows: the samples of a time window (its end live at the newest sample, or held when
// paused and scrolled back), thinned for drawing to two points per pixel column so a 30-minute window
// of 120 000 samples draws as fast as a 10-second one and keeps its spikes (min and max per column).
import type { SeriesStore } from './series-store';

/** The windows the plot offers, ms: 10 s to 30 min. */
export const WINDOWS_MS = [10_000, 30_000, 60_000, 120_000, 300_000, 600_000, 1_800_000] as const;
export const MIN_WINDOW_MS = WINDOWS_MS[0];
export const MAX_WINDOW_MS = WINDOWS_MS[WINDOWS_MS.length - 1]!;

export interface WindowRange {
  start_ms: number;
  end_ms: number;
  /** Sample indices [from, to) inside [start_ms, end_ms]. */
  from: number;
  to: number;
}

/** A window length the plot offers; anything else is refused with the allowed range. */
export function checkWindow(window_ms: number): number {
  if (!Number.isFinite(window_ms) || window_ms < MIN_WINDOW_MS || window_ms > MAX_WINDOW_MS) {
    throw new RangeError(`plot window ${window_ms} ms is outside ${MIN_WINDOW_MS}–${MAX_WINDOW_MS} ms (10 s to 30 min)`);
  }
  return window_ms;
}

/**
 * The window ending at `end_ms` (null = live, at the newest sample), clamped so a window scrolled back
 * past the oldest sample still ends inside the data.
 */
export function selectWindow(store: SeriesStore, window_ms: number, end_ms: number | null): WindowRange {
  checkWindow(window_ms);
  if (store.length === 0) {
    const end = end_ms ?? 0;
    return { start_ms: end - window_ms, end_ms: end, from: 0, to: 0 };
  }
  const newest = store.timeAt(store.length - 1);
  const oldest = store.timeAt(0);
  const end = end_ms === null ? newest : Math.min(newest, Math.max(end_ms, oldest));
  const start = end - window_ms;
  return { start_ms: start, end_ms: end, from: store.lowerBound(start), to: store.upperBound(end) };
}

/** The drawn data: times in seconds, and one array per signal with null for gaps (uPlot's aligned data). */
export type PlotData = [number[], ...(number | null)[][]];

/** Every sample [from, to) of `keys`, gaps as null. */
export function rawData(store: SeriesStore, keys: readonly string[], range: WindowRange): PlotData {
  const n = Math.max(0, range.to - range.from);
  const times = new Float64Array(n);
  store.copyTimes(range.from, range.to, times);
  const vals = new Float32Array(n);
  const ys = keys.map((k) => {
    store.copyValues(k, range.from, range.to, vals);
    return Array.from(vals, (v) => (Number.isNaN(v) ? null : v));
  });
  return [Array.from(times, (t) => t / 1000), ...ys];
}

/** One pixel column's summary: its first and last sample time, and per signal the min and max in the order they came. */
interface Column {
  first_s: number;
  last_s: number;
  /** Per signal: [earlier extreme, later extreme], or null for no value in the column. */
  ys: ([number, number] | null)[];
}

/**
 * Thins a window to two points per pixel column. Columns are aligned to multiples of their span in the
 * Core's time, so as the window slides a column already summed stays the same: only columns that were
 * not complete, or are new, are summed again (a 30-min window's redraw reads a few hundred samples, not
 * 120 000). The cache is dropped when the signals, the span or the store's samples (a clear) change.
 */
export class ColumnDecimator {
  private cacheKey = '';
  private readonly cache = new Map<number, Column>();

  data(store: SeriesStore, keys: readonly string[], range: WindowRange, columns: number): PlotData {
    const cols = Math.max(1, Math.floor(columns));
    if (range.to - range.from <= 2 * cols) return rawData(store, keys, range);
    const span_ms = (range.end_ms - range.start_ms) / cols;
    const key = `${store.epoch}|${span_ms}|${keys.join('\u0000')}`;
    if (key !== this.cacheKey) {
      this.cache.clear();
      this.cacheKey = key;
    }
    const oldest_ms = store.timeAt(0);
    const newest_ms = store.timeAt(store.length - 1);
    const c0 = Math.floor(range.start_ms / span_ms);
    const c1 = Math.floor(range.end_ms / span_ms);
    for (const c of this.cache.keys()) if (c < c0 || c > c1) this.cache.delete(c);
    const xs: number[] = [];
    const ys: (number | null)[][] = keys.map(() => []);
    for (let c = c0; c <= c1; c++) {
      // A column is summed once only if its samples can no longer change and the window does not cut it:
      // wholly inside the held samples (the ring has not overwritten any) and inside this window, and past
      // (the newest sample is beyond its end). The columns at the window's edges are summed each time.
      const whole = c * span_ms >= oldest_ms && (c + 1) * span_ms <= newest_ms && c * span_ms >= range.start_ms && (c + 1) * span_ms <= range.end_ms;
      let col = whole ? this.cache.get(c) : undefined;
      if (!col) {
        col = this.sum(store, keys, c * span_ms, (c + 1) * span_ms, range);
        if (whole) this.cache.set(c, col);
      }
      if (Number.isNaN(col.first_s)) continue; // no sample: the line has a gap here
      xs.push(col.first_s, col.last_s);
      for (let k = 0; k < keys.length; k++) {
        const pair = col.ys[k];
        ys[k]!.push(pair ? pair[0] : null, pair ? pair[1] : null);
      }
    }
    return [xs, ...ys];
  }

  /** Min and max of each signal over the samples in [t0, t1) that are also inside the window. */
  private sum(store: SeriesStore, keys: readonly string[], t0_ms: number, t1_ms: number, range: WindowRange): Column {
    const from = Math.max(range.from, store.lowerBound(t0_ms));
    const to = Math.min(range.to, store.lowerBound(t1_ms));
    if (to <= from) return { first_s: NaN, last_s: NaN, ys: keys.map(() => null) };
    const vals = new Float32Array(to - from);
    const ys = keys.map((k): [number, number] | null => {
      store.copyValues(k, from, to, vals);
      let lo = Infinity;
      let hi = -Infinity;
      let loAt = 0;
      let hiAt = 0;
      for (let j = 0; j < vals.length; j++) {
        const v = vals[j]!;
        if (v < lo) {
          lo = v;
          loAt = j;
        }
        if (v > hi) {
          hi = v;
          hiAt = j;
        }
      }
      if (lo === Infinity) return null;
      return loAt <= hiAt ? [lo, hi] : [hi, lo];
    });
    return { first_s: store.timeAt(from) / 1000, last_s: store.timeAt(to - 1) / 1000, ys };
  }
}
