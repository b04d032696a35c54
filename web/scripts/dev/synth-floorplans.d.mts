// Types of synth-floorplans.mjs for the TypeScript test that checks it.
export interface SynthEntry {
  name: string;
  file: string;
  width_px: number;
  height_px: number;
  mm_per_px: number;
  free_area_m2: number;
  robot_sweepable_area_m2: number;
  rooms: number;
  reachable_share: number;
  start_x_mm: number;
  start_y_mm: number;
  dock_x_mm: number;
  dock_y_mm: number;
  dock_heading_deg: number;
}
export function synthPlan(seed: number): { entry: SynthEntry; png: Uint8Array };
