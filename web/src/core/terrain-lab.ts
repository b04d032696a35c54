// Typed facade over the core's `TerrainLab` class (core-rs/wasm/src/terrain_lab.rs): a painted status
// grid flooded into a height map, cut at a level, the cut points sorted and thinned into a path. All of
// it is Rust; this file converts and checks that the JSON answer has the agreed shape.
import type { Wasm, WasmTerrainLab } from './load';
import type { TerrainLabResult } from './rust-types/TerrainLabResult';

/** `TerrainLab.compute(level)`'s answer, declared from the Rust struct (see terrain_lab.rs's header). */
export type TerrainResult = TerrainLabResult;

export type TerrainCellKind = 'obstacle' | 'discovered' | 'unknown';
export type FloodMode = 'report' | 'block';

/** One Terrain Lab in the core. Every setter throws the core's message for a value out of range. */
export class TerrainLabCore {
  private readonly lab: WasmTerrainLab;

  constructor(wasm: Wasm, cols: number, rows: number) {
    this.lab = new wasm.TerrainLab(cols, rows);
  }

  setCell(col: number, row: number, kind: TerrainCellKind): void {
    this.lab.set_cell(col, row, kind);
  }
  setRobot(col: number, row: number): void {
    this.lab.set_robot(col, row);
  }
  setMaxHeight(maxHeight: number): void {
    this.lab.set_max_height(maxHeight);
  }
  /** Minimum distance between kept path points, in cells. */
  setCutPointDistance(cells: number): void {
    this.lab.set_cut_point_distance(cells);
  }
  /** "report" (obstacles seed the flood, as the report) | "block" (the flood stops at obstacles). */
  setFloodMode(mode: string): void {
    this.lab.set_flood_mode(mode);
  }
  clear(): void {
    this.lab.clear();
  }
  compute(level: number): TerrainResult {
    return parseTerrainResult(this.lab.compute(level));
  }
  free(): void {
    this.lab.free();
  }
}

/** Parses the core's answer and checks the fields the page draws; throws naming the first bad field. */
export function parseTerrainResult(json: string): TerrainResult {
  const o: Record<string, unknown> = JSON.parse(json);
  for (const k of ['cols', 'rows', 'max_height', 'cap', 'level']) {
    if (typeof o[k] !== 'number') throw new Error(`TerrainLab result field '${k}' should be a number, got ${JSON.stringify(o[k])}`);
  }
  for (const k of ['heights', 'status', 'cut_points', 'path']) {
    if (!Array.isArray(o[k])) throw new Error(`TerrainLab result field '${k}' should be an array`);
  }
  const r: TerrainResult = JSON.parse(json);
  if (r.heights.length !== r.cols * r.rows) throw new Error(`TerrainLab heights has ${r.heights.length} values for ${r.cols}×${r.rows} cells`);
  return r;
}
