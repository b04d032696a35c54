// Typed facade over the core's `SplineLab` class (core-rs/wasm/src/spline_lab.rs). All the maths is
// in Rust; this file only converts arguments and checks that the JSON answer has the agreed shape,
// so that a drift in the contract fails loudly here instead of drawing nonsense.
import type { Wasm, WasmSplineLab } from './load';
import type { SplineLabResult as CoreSplineLabResult } from './rust-types/SplineLabResult';

export type SplineKernel = 'natural' | 'clamped' | 'catmull-rom';
export const SPLINE_KERNELS: readonly SplineKernel[] = ['natural', 'clamped', 'catmull-rom'];

/** A point on the floor, mm, floor frame (x right, y down). */
export type PointMm = readonly [x_mm: number, y_mm: number];

export interface SplineLabSettings {
  kernel: SplineKernel;
  target_speed_mm_s: number;
  interval_ms: number;
  wheel_offset_mm: number;
  /** Chord-length (non-uniform) spline parameters instead of 0, 1, 2, … */
  chord_length: boolean;
}

/**
 * `SplineLab.compute()`'s answer as the page uses it: the Rust `LabResult` (core/rust-types/, points as
 * `[x_mm, y_mm]`, `speeds` one `[left_mm_s, right_mm_s]` per tick), with the heading optional.
 */
export type SplineLabResult = Omit<CoreSplineLabResult, 'interval_ms' | 'start_heading_deg'> & {
  /** Heading the robot must face before it starts (0 = +x, counter-clockwise on screen), if the core says. */
  start_heading_deg: number | null;
};

/** One long-lived Spline Lab in the core. Call `free()` when done (it owns WASM memory). */
export class SplineLabCore {
  private readonly lab: WasmSplineLab;

  constructor(wasm: Wasm) {
    this.lab = new wasm.SplineLab();
  }

  /**
   * Runs the core on the way points with the settings. Throws the core's own error (it names the
   * offending value and the allowed range) for input the core rejects.
   */
  compute(points: readonly PointMm[], settings: SplineLabSettings): SplineLabResult {
    this.lab.set_points(Float64Array.from(points, (p) => p[0]), Float64Array.from(points, (p) => p[1]));
    this.lab.set_kernel(settings.kernel);
    this.lab.set_params(settings.target_speed_mm_s, settings.interval_ms, settings.wheel_offset_mm);
    this.lab.set_chord_length(settings.chord_length);
    return parseSplineLabResult(this.lab.compute());
  }

  free(): void {
    this.lab.free();
  }
}

/** The core's 1-D spline through `values` (nodes at 0, 1, 2, …), `samplesPerSegment` samples per segment. */
export function splineSample(wasm: Wasm, values: readonly number[], kernel: SplineKernel, samplesPerSegment: number): Float64Array {
  return wasm.spline_sample(Float64Array.from(values), kernel, samplesPerSegment);
}

/** Parses and shape-checks `SplineLab.compute()`'s JSON. Throws naming the first field that is wrong. */
export function parseSplineLabResult(json: string): SplineLabResult {
  let raw: unknown;
  try {
    raw = JSON.parse(json);
  } catch (e) {
    throw new Error(`SplineLab.compute() returned text that is not JSON: ${(e as Error).message}`);
  }
  if (typeof raw !== 'object' || raw === null) throw new Error('SplineLab.compute() returned JSON that is not an object');
  const o = raw as Record<string, unknown>;
  return {
    curve: pairs(o, 'curve'),
    left: pairs(o, 'left'),
    right: pairs(o, 'right'),
    left_nodes: pairs(o, 'left_nodes'),
    right_nodes: pairs(o, 'right_nodes'),
    speeds: pairs(o, 'speeds'),
    path_length_mm: num(o, 'path_length_mm'),
    max_wheel_speed_mm_s: num(o, 'max_wheel_speed_mm_s'),
    ticks: num(o, 'ticks'),
    start_heading_deg: o.start_heading_deg === undefined ? null : num(o, 'start_heading_deg'),
  };
}

function num(o: Record<string, unknown>, key: string): number {
  const v = o[key];
  if (typeof v !== 'number' || !Number.isFinite(v)) throw new Error(`SplineLab result field '${key}' should be a finite number, got ${JSON.stringify(v)}`);
  return v;
}

function pairs(o: Record<string, unknown>, key: string): [number, number][] {
  const v = o[key];
  if (!Array.isArray(v)) throw new Error(`SplineLab result field '${key}' should be an array of [x, y] pairs, got ${typeof v}`);
  for (let i = 0; i < v.length; i++) {
    const p: unknown = v[i];
    if (!Array.isArray(p) || p.length !== 2 || typeof p[0] !== 'number' || typeof p[1] !== 'number') {
      throw new Error(`SplineLab result field '${key}[${i}]' should be a pair of numbers, got ${JSON.stringify(p)}`);
    }
  }
  return v as [number, number][];
}
