// The Spline Lab's pure helpers: floor↔canvas mapping, way-point editing, plot axes.
import { describe, expect, it } from 'vitest';
import { clampToRect, ViewTransform } from '../../web/src/labs/spline-lab/view';
import { WayPoints } from '../../web/src/labs/spline-lab/waypoints';
import { niceStep, plotAxes, tickAt, xOf, yOf } from '../../web/src/labs/spline-lab/speed-plot';

describe('ViewTransform.fit', () => {
  const world = { x_mm: 0, y_mm: 0, width_mm: 4000, height_mm: 2000 };
  it('fits the limiting side exactly and centres the other', () => {
    const v = ViewTransform.fit(world, 848, 600, 24); // usable 800 × 552: width limits, 0.2 px/mm
    expect(v.scale_px_per_mm).toBeCloseTo(0.2, 12);
    expect(v.toCanvas(0, 0)).toEqual([24, 100]); // (600 − 400) / 2 = 100
    expect(v.toCanvas(4000, 2000)).toEqual([824, 500]);
  });
  it('keeps y down (floor frame = canvas frame: no flip)', () => {
    const v = ViewTransform.fit(world, 848, 600, 24);
    expect(v.toCanvas(0, 1000)[1]).toBeGreaterThan(v.toCanvas(0, 0)[1]);
  });
  it('toFloor inverts toCanvas', () => {
    const v = ViewTransform.fit(world, 1000, 700);
    const [x, y] = v.toFloor(...v.toCanvas(1234.5, 987.25));
    expect(x).toBeCloseTo(1234.5, 9);
    expect(y).toBeCloseTo(987.25, 9);
  });
  it('clamps points to the floor', () => {
    expect(clampToRect(-5, 2500, world)).toEqual([0, 2000]);
    expect(clampToRect(100, 200, world)).toEqual([100, 200]);
  });
});

describe('WayPoints', () => {
  it('adds, moves and removes, ignoring out-of-range indices', () => {
    const w = new WayPoints();
    expect(w.add(0, 0)).toBe(0);
    expect(w.add(100, 0)).toBe(1);
    w.move(1, 100, 50);
    w.move(7, 1, 1);
    expect(w.points).toEqual([[0, 0], [100, 50]]);
    expect(w.remove(5)).toBe(false);
    expect(w.remove(0)).toBe(true);
    expect(w.points).toEqual([[100, 50]]);
  });
  it('hits the nearest point within the radius, the later one on overlap', () => {
    const w = new WayPoints();
    w.replace([[0, 0], [50, 0], [50, 0]]);
    expect(w.hit(10, 0, 20)).toBe(0);
    expect(w.hit(45, 0, 20)).toBe(2);
    expect(w.hit(200, 0, 20)).toBe(-1);
  });
});

describe('speed plot axes', () => {
  it('picks 1-2-5 steps', () => {
    expect(niceStep(500, 5)).toBe(100);
    expect(niceStep(620, 4)).toBe(200);
    expect(niceStep(0.3, 3)).toBeCloseTo(0.1, 12);
    expect(niceStep(0)).toBe(1);
  });
  it('always shows 0 and the 500 mm/s limit, and reaches a reversing wheel', () => {
    const a = plotAxes([[200, 200], [300, -120]], 600, 200);
    expect(a.y_min_mm_s).toBeLessThanOrEqual(-120);
    expect(a.y_max_mm_s).toBeGreaterThanOrEqual(500);
    expect(yOf(a, a.y_max_mm_s)).toBeCloseTo(a.box.top, 9);
    expect(yOf(a, a.y_min_mm_s)).toBeCloseTo(a.box.top + a.box.height, 9);
  });
  it('maps pointer x back to the tick under it', () => {
    const speeds = Array.from({ length: 11 }, () => [100, 100] as [number, number]);
    const a = plotAxes(speeds, 600, 200);
    for (const t of [0, 3, 10]) expect(tickAt(a, xOf(a, t))).toBe(t);
    expect(tickAt(a, 0)).toBeNull();
  });
});
