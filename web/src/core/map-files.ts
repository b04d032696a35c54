// Typed facade over the map-file bindings (core-rs/wasm/src/map_files.rs): the robot map and the heat
// map out of a maps blob (`RobotCore.exportMaps`) as ROS map_server PGM + YAML and PNG, and a floor
// plan out of a map_server YAML and its image (PGM, or PNG). The core checks every field and reads the
// shades as map_server does; the PNG codec (fast-png) and the YAML parser (js-yaml) run here, loaded on
// first use, so the core's module carries neither. Every function throws a message naming the value
// and what is allowed for a bad blob or file.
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

type PixelsLike = { width_px: number; height_px: number; channels: number; data(): Uint8Array; free(): void };

async function encodePng(p: PixelsLike): Promise<Uint8Array> {
  try {
    const { encode } = await import('fast-png');
    return encode({ width: p.width_px, height: p.height_px, channels: p.channels, depth: 8, data: p.data() });
  } finally {
    p.free();
  }
}

/** The robot map as an 8-bit greyscale PNG of the PGM's shades (0 occupied, 254 free, 205 unknown). */
export async function robotMapPng(wasm: Wasm, blob: Uint8Array): Promise<Uint8Array> {
  return encodePng(wasm.robot_map_grey(blob));
}

/** The heat map as an RGBA PNG in the given `#rrggbb` colours (alpha = heat). */
export async function heatMapPng(wasm: Wasm, blob: Uint8Array, openColor: string, collisionColor: string): Promise<Uint8Array> {
  return encodePng(wasm.heat_map_rgba(blob, openColor, collisionColor));
}

/** RGBA (alpha 255 = wall) as a PNG: how the saved session keeps an imported floor plan. */
export async function rgbaPng(width_px: number, height_px: number, rgba: Uint8Array): Promise<Uint8Array> {
  const { encode } = await import('fast-png');
  return encode({ width: width_px, height: height_px, channels: 4, depth: 8, data: rgba });
}

/** A floor plan read as map_server reads it: walls (occupied and unknown) opaque, floor clear. */
export interface MapServerPlan {
  width_px: number;
  height_px: number;
  mm_per_px: number;
  /** RGBA, alpha 255 = wall: the emulator's convention. */
  rgba: Uint8Array;
  /** [x m, y m, yaw rad] of the lower-left pixel, y up. */
  origin: number[];
  /** The image the YAML names, as found among the files. */
  image: string;
}

const baseName = (path: string): string => path.split(/[\\/]/).pop() ?? path;

/** The YAML's document as JSON for the core's checks; a YAML syntax error is named here. */
async function yamlAsJson(text: string): Promise<string> {
  const { load } = await import('js-yaml');
  let doc: unknown;
  try {
    doc = load(text);
  } catch (e) {
    throw new Error(`the map YAML cannot be read: ${(e as Error).message.split('\n')[0]}`);
  }
  if (doc === undefined) throw new Error('the map YAML cannot be read: the file is empty');
  return JSON.stringify(doc);
}

/** 8-bit pixels of a PNG with its channels as stored (grey, grey + alpha, RGB, RGBA): map_server's
 *  reading depends on whether the image has an alpha channel. */
async function pngPixels(name: string, bytes: Uint8Array): Promise<{ width: number; height: number; channels: number; data: Uint8Array }> {
  const { decode, convertIndexedToRgb } = await import('fast-png');
  let png;
  try {
    png = decode(bytes);
  } catch (e) {
    throw new Error(`${name} is not a readable PNG: ${(e as Error).message}`);
  }
  let data: Uint8Array | Uint16Array = png.data as Uint8Array | Uint16Array;
  let channels = png.channels;
  if (png.palette) {
    data = convertIndexedToRgb(png);
    channels = data.length / (png.width * png.height);
  }
  const depth = png.palette ? 8 : png.depth;
  const out = new Uint8Array(data.length);
  // 16-bit samples keep their high byte; 1-, 2- and 4-bit grey is stretched to 0…255.
  const scale = depth === 16 ? 1 / 257 : depth < 8 ? 255 / (2 ** depth - 1) : 1;
  for (let i = 0; i < data.length; i++) out[i] = Math.round(data[i]! * scale);
  return { width: png.width, height: png.height, channels, data: out };
}

/** `files` are the YAML's companions by name; the YAML's `image` is found among them by file name. */
export async function floorPlanFromFiles(wasm: Wasm, yamlText: string, files: { name: string; bytes: Uint8Array }[]): Promise<MapServerPlan> {
  const json = await yamlAsJson(yamlText);
  const image = wasm.map_yaml_image(json);
  const file = files.find((f) => baseName(f.name) === baseName(image));
  if (!file) {
    const given = files.length ? files.map((f) => `"${f.name}"`).join(', ') : 'none';
    throw new Error(`the map YAML names the image "${image}", which is not among the files given (${given})`);
  }
  const b = file.bytes;
  const isPgm = b.length >= 2 && b[0] === 0x50 && (b[1] === 0x35 || b[1] === 0x32);
  const isPng = b.length >= 4 && b[0] === 0x89 && b[1] === 0x50 && b[2] === 0x4e && b[3] === 0x47;
  let plan;
  if (isPgm) plan = wasm.floor_plan_from_pgm(json, b);
  else if (isPng) {
    const p = await pngPixels(file.name, b);
    plan = wasm.floor_plan_from_pixels(json, p.width, p.height, p.channels, p.data);
  } else throw new Error(`the image "${file.name}" is neither a PGM (P5 or P2) nor a PNG; map_server images here must be one of those`);
  try {
    return { width_px: plan.width_px, height_px: plan.height_px, mm_per_px: plan.mm_per_px, rgba: plan.rgba(), origin: Array.from(plan.origin()), image: file.name };
  } finally {
    plan.free();
  }
}
