// The Plots panel's data side (web/src/ui/interface/plots/): the bounded ring of samples, the window
// the plot shows (live, paused, scrolled back), the thinning for drawing, the CSV of the shown window,
// and the samples taken from the Core's snapshots (the derived tracked speed against a known motion).
import { describe, expect, it } from 'vitest';
import type { CoreSnapshot } from '../../web/src/core/types';
import { columnTitle, plotCsv } from '../../web/src/ui/interface/plots/plot-csv';
import { checkWindow, ColumnDecimator, rawData, selectWindow } from '../../web/src/ui/interface/plots/plot-window';
import { SERIES_CAPACITY, SeriesStore } from '../../web/src/ui/interface/plots/series-store';
import { BATTERY_PERCENT, SignalSampler, signalUnit, TRACKED_HEADING, TRACKED_SPEED } from '../../web/src/ui/interface/plots/signals';

/** `n` samples 15 ms apart (the stream period) from t0, signal `a` = index, `b` = 2 × index. */
function filled(n: number, capacity = SERIES_CAPACITY, t0 = 0): SeriesStore {
  const s = new SeriesStore(capacity);
  for (let i = 0; i < n; i++) s.push(t0 + i * 15, { a: i, b: 2 * i });
  return s;
}

function values(s: SeriesStore, key: string): number[] {
  return Array.from({ length: s.length }, (_, i) => s.valueAt(key, i));
}

describe('SeriesStore', () => {
  it('holds 30 minutes at the 66.7 Hz stream rate', () => {
    expect(SERIES_CAPACITY * 15).toBeGreaterThanOrEqual(30 * 60 * 1000);
  });

  it('keeps the newest samples once full, oldest first', () => {
    const s = filled(8, 5);
    expect(s.length).toBe(5);
    expect(Array.from({ length: 5 }, (_, i) => s.timeAt(i))).toEqual([45, 60, 75, 90, 105]);
    expect(values(s, 'a')).toEqual([3, 4, 5, 6, 7]);
    expect(values(s, 'b')).toEqual([6, 8, 10, 12, 14]);
  });

  it('a signal missing from a sample is a gap, one appearing late has gaps before it', () => {
    const s = new SeriesStore(10);
    s.push(0, { a: 1 });
    s.push(15, { a: 2, c: 7 });
    s.push(30, { c: 8 });
    expect(values(s, 'a')).toEqual([1, 2, NaN]);
    expect(values(s, 'c')).toEqual([NaN, 7, 8]);
    expect(s.signals()).toEqual(['a', 'c']);
    expect(s.valueAt('nope', 0)).toBeNaN();
  });

  it('a time going backwards is a new recording: the ring starts again', () => {
    const s = filled(4, 10, 1000);
    s.push(10, { z: 1 });
    expect(s.length).toBe(1);
    expect(s.signals()).toEqual(['z']);
  });

  it('refuses a bad capacity or sample time, naming the value', () => {
    expect(() => new SeriesStore(1)).toThrow(/capacity 1 must be an integer ≥ 2/);
    expect(() => filled(1).push(Number.NaN, {})).toThrow(/sample time NaN ms/);
  });

  it('finds times by binary search and copies runs across the wrap', () => {
    const s = filled(13, 10); // times 45 … 180, the ring wrapped
    expect(s.lowerBound(0)).toBe(0);
    expect(s.lowerBound(100)).toBe(4); // 105
    expect(s.lowerBound(105)).toBe(4);
    expect(s.upperBound(105)).toBe(5);
    expect(s.upperBound(1e9)).toBe(10);
    const out = new Float32Array(6);
    s.copyValues('a', 2, 8, out);
    expect(Array.from(out)).toEqual([5, 6, 7, 8, 9, 10]);
    const t = new Float64Array(6);
    s.copyTimes(2, 8, t);
    expect(Array.from(t)).toEqual([75, 90, 105, 120, 135, 150]);
  });
});

describe('the plot window', () => {
  it('offers 10 s to 30 min and refuses anything else with the range', () => {
    expect(checkWindow(10_000)).toBe(10_000);
    expect(checkWindow(1_800_000)).toBe(1_800_000);
    expect(() => checkWindow(5_000)).toThrow(/5000 ms is outside 10000–1800000 ms/);
    expect(() => checkWindow(3_600_000)).toThrow(/outside/);
  });

  it('live: the last window ending at the newest sample', () => {
    const s = filled(2000); // 0 … 29 985 ms
    const r = selectWindow(s, 10_000, null);
    expect(r.end_ms).toBe(29_985);
    expect(r.start_ms).toBe(19_985);
    expect(s.timeAt(r.from)).toBeGreaterThanOrEqual(19_985);
    expect(s.timeAt(r.from - 1)).toBeLessThan(19_985);
    expect(r.to).toBe(2000);
  });

  it('paused and scrolled back: the window ends where asked, clamped to the data', () => {
    const s = filled(2000);
    const r = selectWindow(s, 10_000, 15_000);
    expect([r.start_ms, r.end_ms]).toEqual([5_000, 15_000]);
    expect(s.timeAt(r.from)).toBe(5_010); // first multiple of 15 ≥ 5000
    expect(s.timeAt(r.to - 1)).toBe(15_000);
    expect(selectWindow(s, 10_000, 1e9).end_ms).toBe(29_985);
    expect(selectWindow(s, 10_000, -50).end_ms).toBe(0);
    expect(selectWindow(new SeriesStore(4), 10_000, null)).toMatchObject({ from: 0, to: 0 });
  });
});

describe('thinning for drawing', () => {
  it('a window with few samples draws every sample, gaps as null', () => {
    const s = new SeriesStore(10);
    s.push(0, { a: 1 });
    s.push(1000, { b: 5 });
    s.push(2000, { a: 3 });
    const expected = [[0, 1, 2], [1, null, 3], [null, 5, null]];
    expect(rawData(s, ['a', 'b'], selectWindow(s, 10_000, null))).toEqual(expected);
    expect(new ColumnDecimator().data(s, ['a', 'b'], selectWindow(s, 10_000, null), 100)).toEqual(expected);
  });

  it('30 min of samples draw as 2 points per column, min and max kept in the order they came', () => {
    const n = 120_000;
    const s = new SeriesStore(n);
    for (let i = 0; i < n; i++) s.push(i * 15, { a: i === 50_000 ? 1000 : i === 50_001 ? -1000 : Math.sin(i / 500) });
    const d = new ColumnDecimator().data(s, ['a'], selectWindow(s, 1_800_000, null), 600);
    expect(d[0].length).toBeLessThanOrEqual(2 * 601); // the first column may straddle the window's start
    expect(d[0].length).toBeGreaterThan(1100);
    const ys = d[1] as number[];
    expect(Math.max(...ys)).toBe(1000);
    expect(Math.min(...ys)).toBe(-1000);
    expect(ys.indexOf(1000)).toBeLessThan(ys.indexOf(-1000)); // the spike's rise before its fall
    for (let i = 1; i < d[0].length; i++) expect(d[0][i]!).toBeGreaterThanOrEqual(d[0][i - 1]!);
    expect(d[0][0]!).toBeGreaterThanOrEqual(0);
  });

  it('a column summed once and reused as the window slides gives what summing afresh gives', () => {
    const s = new SeriesStore(20_000); // smaller than the window: the ring overwrites columns still shown
    const kept = new ColumnDecimator();
    let i = 0;
    const feed = (k: number): void => {
      for (const end = i + k; i < end; i++) s.push(i * 15, i % 97 === 0 ? { a: Math.cos(i) * 50 } : { a: Math.sin(i / 40), b: (i * 7919) % 101 });
    };
    feed(15_000);
    for (let step = 0; step < 25; step++) {
      feed(37 + step * 53);
      for (const end_ms of [null, i * 15 - 40_000]) {
        const r = selectWindow(s, 300_000, end_ms);
        expect(kept.data(s, ['a', 'b'], r, 400)).toEqual(new ColumnDecimator().data(s, ['a', 'b'], r, 400));
      }
    }
    s.clear(); // a new Core: nothing of the old columns may show
    for (let k = 0; k < 3000; k++) s.push(k * 15, { a: 5 });
    const r = selectWindow(s, 10_000, null);
    expect(kept.data(s, ['a', 'b'], r, 200)).toEqual(new ColumnDecimator().data(s, ['a', 'b'], r, 200));
  });
});

describe('CSV of the shown window', () => {
  it('has a header with units and one row per sample of the window, gaps empty', () => {
    const s = new SeriesStore(100);
    s.push(1000, { voltage_mv: 15_210, angle_deg: 0.1 });
    s.push(1015, { voltage_mv: 15_209 });
    s.push(20_000, { voltage_mv: 15_000, angle_deg: -2.5 });
    const r = selectWindow(s, 10_000, 12_000); // 2 … 12 s: no sample, the header alone
    expect(plotCsv(s, ['voltage_mv', 'angle_deg'], signalUnit, r)).toBe('time_s,voltage_mv (mV),angle_deg (°)\n');
    const all = selectWindow(s, 30_000, null);
    expect(plotCsv(s, ['voltage_mv', 'angle_deg', 'bumps.left'], signalUnit, all)).toBe(
      'time_s,voltage_mv (mV),angle_deg (°),bumps.left\n' +
        '1.000,15210,0.1,\n' +
        '1.015,15209,,\n' +
        '20.000,15000,-2.5,\n',
    );
  });

  it('quotes a title with a comma', () => {
    expect(columnTitle('a,b', 'mm')).toBe('"a,b (mm)"');
    expect(columnTitle('x', '')).toBe('x');
  });
});

function snap(over: { time_ms: number; frames: number; x_mm?: number; y_mm?: number; heading_deg?: number; sensors?: Record<string, number | boolean>; percent?: number }): CoreSnapshot {
  return {
    time_ms: over.time_ms,
    frames: over.frames,
    pose: { x_mm: over.x_mm ?? 0, y_mm: over.y_mm ?? 0, heading_deg: over.heading_deg ?? 0 },
    sensors: over.sensors ?? {},
    ir_range_mm: null,
    battery: over.percent === undefined ? null : ({ percent: over.percent } as CoreSnapshot['battery']),
  } as CoreSnapshot;
}

describe('samples from snapshots', () => {
  it('one sample per new sensor frame; on/off fields as 1/0; battery in %', () => {
    const sm = new SignalSampler();
    const a = sm.sample(snap({ time_ms: 0, frames: 1, sensors: { voltage_mv: 15000, bump_left: true }, percent: 80 }))!;
    expect(a).toMatchObject({ voltage_mv: 15000, bump_left: 1, [BATTERY_PERCENT]: 80, [TRACKED_HEADING]: 0 });
    expect(sm.sample(snap({ time_ms: 5, frames: 1 }))).toBeNull();
    expect(signalUnit(BATTERY_PERCENT)).toBe('%');
  });

  it('frames that came bunched, before the Core clock moved a millisecond, add no second sample at that time', () => {
    const sm = new SignalSampler();
    expect(sm.sample(snap({ time_ms: 12_915, frames: 7 }))).not.toBeNull();
    expect(sm.sample(snap({ time_ms: 12_915.4, frames: 8 }))).toBeNull();
    expect(sm.sample(snap({ time_ms: 12_930, frames: 9 }))).not.toBeNull();
    // A new Core (its time and frames start again) samples from its first frame.
    expect(sm.sample(snap({ time_ms: 15, frames: 1 }))).not.toBeNull();
    expect(signalUnit(TRACKED_SPEED)).toBe('mm/s');
  });

  it('the tracked speed is the forward speed over 200 ms of tracked poses, negative backing up', () => {
    // Heading 90° faces up the image (−y): 250 mm/s forward is y falling 3.75 mm per 15 ms frame.
    const sm = new SignalSampler();
    let last = 0;
    for (let i = 0; i < 40; i++) last = sm.sample(snap({ time_ms: i * 15, frames: i + 1, x_mm: 1000, y_mm: 5000 - 3.75 * i, heading_deg: 90 }))![TRACKED_SPEED] ?? NaN;
    expect(last).toBeCloseTo(250, 6);
    const back = new SignalSampler();
    for (let i = 0; i < 40; i++) last = back.sample(snap({ time_ms: i * 15, frames: i + 1, x_mm: 1000 - 1.5 * i, y_mm: 0, heading_deg: 0 }))![TRACKED_SPEED] ?? NaN;
    expect(last).toBeCloseTo(-100, 6);
  });
});
