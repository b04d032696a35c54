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

/**
 * Samples [from, to) of `keys` as plot data, at most 2 × `columns` points: each column's first and last
 * sample time carries the column's min and max of each signal, in the order they occurred.
 */
export function decimate(store: SeriesStore, keys: readonly string[], range: WindowRange, columns: number): PlotData {
  const n = Math.max(0, range.to - range.from);
  const times = new Float64Array(n);
  store.copyTimes(range.from, range.to, times);
  const cols = Math.max(1, Math.floor(columns));
  const vals = new Float32Array(n);
  if (n <= 2 * cols) {
    const xs = Array.from(times, (t) => t / 1000);
    const ys = keys.map((k) => {
      store.copyValues(k, range.from, range.to, vals);
      return Array.from(vals, (v) => (Number.isNaN(v) ? null : v));
    });
    return [xs, ...ys];
  }
  // Column edges in sample indices, by time so a stalled stream leaves a visible gap.
  const span = range.end_ms - range.start_ms;
  const edges: number[] = [0];
  let i = 0;
  for (let c = 1; c <= cols; c++) {
    const t = range.start_ms + (span * c) / cols;
    while (i < n && times[i]! < t) i++;
    if (c === cols) i = n;
    if (i > edges[edges.length - 1]!) edges.push(i);
  }
  const xs: number[] = [];
  for (let e = 1; e < edges.length; e++) {
    xs.push(times[edges[e - 1]!]! / 1000, times[edges[e]! - 1]! / 1000);
  }
  const ys = keys.map((k) => {
    store.copyValues(k, range.from, range.to, vals);
    const out: (number | null)[] = new Array(xs.length);
    for (let e = 1; e < edges.length; e++) {
      let lo = Infinity;
      let hi = -Infinity;
      let loAt = 0;
      let hiAt = 0;
      for (let j = edges[e - 1]!; j < edges[e]!; j++) {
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
      const o = 2 * (e - 1);
      if (lo === Infinity) {
        out[o] = null;
        out[o + 1] = null;
      } else if (loAt <= hiAt) {
        out[o] = lo;
        out[o + 1] = hi;
      } else {
        out[o] = hi;
        out[o + 1] = lo;
      }
    }
    return out;
  });
  return [xs, ...ys];
}
