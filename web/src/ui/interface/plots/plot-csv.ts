// The shown window as CSV, at full resolution (every sample, not the drawn thinning): one row per
// sample, the Core's time in seconds first, a column per plotted signal headed with its unit.
import type { SeriesStore } from './series-store';
import type { WindowRange } from './plot-window';

/** `name (unit)`, or the bare name for a unitless signal (a count, a bit). */
export function columnTitle(key: string, unit: string): string {
  const title = unit ? `${key} (${unit})` : key;
  // RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
  return /[",\r\n]/.test(title) ? `"${title.replace(/"/g, '""')}"` : title;
}

/** float32 samples printed with the 7 digits they hold, so 0.1 reads 0.1, not 0.10000000149. */
function cell(v: number): string {
  return Number.isNaN(v) ? '' : String(+v.toPrecision(7));
}

export function plotCsv(store: SeriesStore, keys: readonly string[], unitOf: (key: string) => string, range: WindowRange): string {
  const lines = [['time_s', ...keys.map((k) => columnTitle(k, unitOf(k)))].join(',')];
  for (let i = range.from; i < range.to; i++) {
    const row = [(store.timeAt(i) / 1000).toFixed(3)];
    for (const k of keys) row.push(cell(store.valueAt(k, i)));
    lines.push(row.join(','));
  }
  return lines.join('\n') + '\n';
}
