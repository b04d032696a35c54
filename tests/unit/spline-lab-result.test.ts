// The facade's shape check of SplineLab.compute()'s JSON: a drift in the contract fails naming the field.
import { describe, expect, it } from 'vitest';
import { parseSplineLabResult } from '../../web/src/core/spline-lab';

const good = {
  curve: [[0, 0], [1, 0]],
  left: [[0, -1], [1, -1]],
  right: [[0, 1], [1, 1]],
  left_nodes: [[0, -1]],
  right_nodes: [[0, 1]],
  speeds: [[200, 200]],
  path_length_mm: 1,
  max_wheel_speed_mm_s: 200,
  ticks: 1,
};

describe('parseSplineLabResult', () => {
  it('accepts the contract shape', () => {
    expect(parseSplineLabResult(JSON.stringify(good)).speeds).toEqual([[200, 200]]);
  });
  it('reads the optional start heading when the core sends it', () => {
    expect(parseSplineLabResult(JSON.stringify(good)).start_heading_deg).toBeNull();
    expect(parseSplineLabResult(JSON.stringify({ ...good, start_heading_deg: -30 })).start_heading_deg).toBe(-30);
  });
  it('names a missing or mistyped field', () => {
    const { ticks: _t, ...noTicks } = good;
    expect(() => parseSplineLabResult(JSON.stringify(noTicks))).toThrow(/'ticks' should be a finite number/);
    expect(() => parseSplineLabResult(JSON.stringify({ ...good, curve: [[0, 0, 0]] }))).toThrow(/'curve\[0\]' should be a pair/);
    expect(() => parseSplineLabResult(JSON.stringify({ ...good, left: 3 }))).toThrow(/'left' should be an array/);
  });
  it('rejects text that is not JSON', () => {
    expect(() => parseSplineLabResult('nope')).toThrow(/not JSON/);
  });
});
