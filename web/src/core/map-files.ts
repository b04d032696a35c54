// Typed facade over the map-file bindings (core-rs/wasm/src/map_files.rs): the robot map and the heat
// map out of a maps blob (`RobotCore.exportMaps`) as ROS map_server PGM + YAML and PNG, and a floor
// plan out of a map_server YAML and its image. Every function throws the core's message (naming the
// value and what is allowed) for a bad blob or file.
import type { Wasm } from './load';

/** The robot map as map_server files: `<stem>.pgm` and `<stem>.yaml` naming it. */
export interface RobotMapFiles {
  pgmName: string;
  pgm: Uint8Array;
  yamlName: string;
  yaml: string;
}

export function robotMapFiles(wasm: Wasm, blob: Uint8Array, stem: string): RobotMapFiles {
  const pgmName = `${stem}.pgm`;
  return { pgmName, pgm: wasm.robot_map_pgm(blob), yamlName: `${stem}.yaml`, yaml: wasm.robot_map_yaml(blob, pgmName) };
}

/** The robot map as a greyscale PNG of the PGM's shades (0 occupied, 254 free, 205 unknown). */
export function robotMapPng(wasm: Wasm, blob: Uint8Array): Uint8Array {
  return wasm.robot_map_png(blob);
}

/** The heat map as an RGBA PNG in the given `#rrggbb` colours. */
export function heatMapPng(wasm: Wasm, blob: Uint8Array, openColor: string, collisionColor: string): Uint8Array {
  return wasm.heat_map_png(blob, openColor, collisionColor);
}

/** A floor plan read as map_server reads it: walls (occupied and unknown) opaque, floor clear. */
export interface MapServerPlan {
  width_px: number;
  height_px: number;
  mm_per_px: number;
  /** RGBA, alpha 255 = wall: the emulator's convention. */
  rgba: Uint8Array;
  /** The same as a PNG (what the saved session keeps). */
  png: Uint8Array;
  /** [x m, y m, yaw rad] of the lower-left pixel, y up. */
  origin: number[];
}

/** `files` are the YAML's companions by name; the YAML's `image` is found among them by file name. */
export function floorPlanFromFiles(wasm: Wasm, yamlText: string, files: { name: string; bytes: Uint8Array }[]): MapServerPlan {
  const total = files.reduce((n, f) => n + f.bytes.length, 0);
  const joined = new Uint8Array(total);
  const offsets = new Uint32Array(files.length + 1);
  files.forEach((f, i) => {
    joined.set(f.bytes, offsets[i]);
    offsets[i + 1] = offsets[i] + f.bytes.length;
  });
  const plan = wasm.floor_plan_from_files(yamlText, files.map((f) => f.name), joined, offsets);
  try {
    return { width_px: plan.width_px, height_px: plan.height_px, mm_per_px: plan.mm_per_px, rgba: plan.rgba(), png: plan.png(), origin: Array.from(plan.origin()) };
  } finally {
    plan.free();
  }
}
