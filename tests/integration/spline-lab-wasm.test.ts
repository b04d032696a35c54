// The real WASM core in Node, through the same facade the Spline Lab page uses, checked against
// analytic truth (the same cases the Rust tests use): if the bindings, the JSON or the build drift,
// these numbers change.
import { beforeAll, describe, expect, it } from 'vitest';
import type { Wasm } from '../../web/src/core/load';
import { SplineLabCore, splineSample, type PointMm, type SplineLabSettings } from '../../web/src/core/spline-lab';
import { loadWasmInNode } from '../support/wasm-node';

let wasm: Wasm;
beforeAll(async () => {
  wasm = await loadWasmInNode();
});

const SETTINGS: SplineLabSettings = {
  kernel: 'natural',
  target_speed_mm_s: 200,
  interval_ms: 100,
  wheel_offset_mm: 129,
  chord_length: false,
};

function withLab<T>(f: (lab: SplineLabCore) => T): T {
  const lab = new SplineLabCore(wasm);
  try {
    return f(lab);
  } finally {
    lab.free();
  }
}

describe('spline_sample (1-D splines through nodes at 0, 1, 2, …)', () => {
  it('natural spline on (0, 1, 0, 1): 0.75, 0.5, 0.25 at the segment middles (solved by hand)', () => {
    // S'' = 0 at both ends gives M1 = −M2 = −12/5·…; the middles work out to 3/4, 1/2, 1/4.
    const s = Array.from(splineSample(wasm, [0, 1, 0, 1], 'natural', 2));
    // Two samples per segment (t = 0, 0.5) and the last node: [S0(0), S0(.5), S1(0), S1(.5), S2(0), S2(.5), S2(1)].
    expect(s).toHaveLength(7);
    const expected = [0, 0.75, 1, 0.5, 0, 0.25, 1];
    s.forEach((v, i) => expect(v).toBeCloseTo(expected[i]!, 12));
  });

  it('centripetal Catmull-Rom stays within the nodes’ range on step data (no overshoot)', () => {
    const s = splineSample(wasm, [0, 0, 0, 1, 1, 1], 'catmull-rom', 20);
    expect(Math.min(...s)).toBeGreaterThanOrEqual(-1e-12);
    expect(Math.max(...s)).toBeLessThanOrEqual(1 + 1e-12);
  });

  it('the natural spline on the same step data does overshoot (the report’s "swing back and forth")', () => {
    const s = splineSample(wasm, [0, 0, 0, 1, 1, 1], 'natural', 20);
    expect(Math.min(...s)).toBeLessThan(-0.01);
  });

  it('rejects an unknown kernel and too few nodes with messages naming them', () => {
    expect(() => splineSample(wasm, [0, 1, 2], 'bezier' as never, 4)).toThrow(/bezier/);
    expect(() => splineSample(wasm, [1], 'natural', 4)).toThrow(/1|node/);
  });
});

describe('SplineLab (navigation curve, wheel curves, wheel speeds)', () => {
  it('a straight path: both wheels at the target speed, wheel curves 129 mm to each side', () => {
    const r = withLab((lab) => lab.compute([[0, 0], [1000, 0], [2000, 0]], SETTINGS));
    expect(r.path_length_mm).toBeCloseTo(2000, 6);
    expect(r.ticks).toBe(r.speeds.length);
    expect(r.ticks).toBeGreaterThanOrEqual(99); // 2000 mm / 20 mm per tick
    expect(r.ticks).toBeLessThanOrEqual(101);
    for (const [l, rr] of r.speeds) {
      expect(l).toBeCloseTo(200, 6);
      expect(rr).toBeCloseTo(200, 6);
    }
    expect(r.max_wheel_speed_mm_s).toBeCloseTo(200, 6);
    expect(r.start_heading_deg).toBeCloseTo(0, 9);
    expect(r.left_nodes).toHaveLength(r.ticks + 1); // a node per tick boundary
    // Heading 0 (+x), y down: the robot's left is (0, −1).
    for (const [, y] of r.left) expect(y).toBeCloseTo(-129, 6);
    for (const [, y] of r.right) expect(y).toBeCloseTo(129, 6);
  });

  it('a circle of radius R: wheel speeds in the ratio (R − b)/(R + b), the inner wheel on the turn side', () => {
    const R = 1000;
    const b = 129;
    // Three quarters of a circle, counter-clockwise on screen (y down): heading increases, so it turns
    // left and the left wheel is the inner one.
    const pts: PointMm[] = Array.from({ length: 28 }, (_, i) => {
      const phi = (i / 27) * 1.5 * Math.PI;
      return [R * Math.cos(phi), -R * Math.sin(phi)] as const;
    });
    const r = withLab((lab) => lab.compute(pts, { ...SETTINGS, kernel: 'natural' }));
    const mid = r.speeds.slice(Math.floor(r.ticks * 0.3), Math.floor(r.ticks * 0.7));
    expect(mid.length).toBeGreaterThan(10);
    for (const [l, rr] of mid) {
      expect(l).toBeLessThan(rr);
      expect(l / rr).toBeCloseTo((R - b) / (R + b), 2);
      expect((l + rr) / 2).toBeCloseTo(200, -0.5); // centre speed within ~1.6 mm/s of the target
    }
    expect(r.path_length_mm).toBeCloseTo(1.5 * Math.PI * R, -1); // within ~5 mm of 4712 mm
    // Starting at (R, 0) going counter-clockwise on screen: the first heading is about 90° (facing −y,
    // up); not exactly, because the natural end condition (S'' = 0) bends the first segment's tangent.
    expect(Math.abs(r.start_heading_deg! - 90)).toBeLessThan(5);
  });

  it('a hairpin at full target speed never asks a wheel for more than 500 mm/s', () => {
    const r = withLab((lab) =>
      lab.compute([[0, 0], [800, 0], [900, 100], [800, 200], [0, 200]], { ...SETTINGS, target_speed_mm_s: 500 }),
    );
    expect(r.max_wheel_speed_mm_s).toBeLessThanOrEqual(500 + 1e-9);
    for (const [l, rr] of r.speeds) {
      expect(Number.isFinite(l) && Number.isFinite(rr)).toBe(true);
      expect(Math.abs(l)).toBeLessThanOrEqual(500 + 1e-9);
      expect(Math.abs(rr)).toBeLessThanOrEqual(500 + 1e-9);
    }
  });

  it('passes the kernel and chord-length choices through to the core', () => {
    // Uneven spacing: uniform and chord-length parameters give different curves (equal spacing would not).
    const pts: PointMm[] = [[0, 0], [100, 0], [1100, 600], [1200, 600]];
    const len = (s: Partial<SplineLabSettings>) => withLab((lab) => lab.compute(pts, { ...SETTINGS, ...s }).path_length_mm);
    const uniform = len({});
    expect(len({ chord_length: true })).not.toBeCloseTo(uniform, 3);
    expect(len({ kernel: 'catmull-rom' })).not.toBeCloseTo(uniform, 3);
    expect(len({ kernel: 'clamped' })).not.toBeCloseTo(uniform, 3);
    // Every curve through these points is at least as long as the polyline through them.
    for (const s of [{}, { chord_length: true }, { kernel: 'catmull-rom' as const }]) {
      expect(len(s)).toBeGreaterThanOrEqual(100 + Math.hypot(1000, 600) + 100 - 1e-6);
    }
  });

  it('rejects degenerate input with an error, not a crash, and keeps working afterwards', () => {
    withLab((lab) => {
      expect(() => lab.compute([[0, 0]], SETTINGS)).toThrow();
      expect(() => lab.compute([[0, 0], [0, 0], [100, 0]], SETTINGS)).toThrow(/duplicate|same|identical/i);
      expect(() => lab.compute([[0, 0], [100, 0]], { ...SETTINGS, interval_ms: 0 })).toThrow(/interval/i);
      expect(() => lab.compute([[0, 0], [Number.NaN, 0]], SETTINGS)).toThrow();
      expect(lab.compute([[0, 0], [100, 0]], SETTINGS).path_length_mm).toBeCloseTo(100, 6);
    });
  });
});
