// Floor plans for the emulator: the bundled ones listed in public/maps/index.json, or the user's own PNG
// with its scale. The RGBA goes to the emulator worker; the image is the viewport's Physical layer.
import type { Pose } from '../../core/types';
import { freeStart } from './free-start';
import { h } from '../dom';
import { checkPngBlob, checkScale } from './map-limits';

const ROBOT_RADIUS_MM = 165;

export interface BundledMap {
  name: string;
  file: string;
  mm_per_px: number;
  start_x_mm: number;
  start_y_mm: number;
  /** The Home Base's emitter (web/scripts/place-docks.mjs), beams along the heading. */
  dock_x_mm?: number;
  dock_y_mm?: number;
  dock_heading_deg?: number;
  license?: string;
}

export interface FloorPlan {
  name: string;
  width_px: number;
  height_px: number;
  mm_per_px: number;
  rgba: Uint8Array;
  image: HTMLCanvasElement;
  start: Pose;
  /** The map's own Home Base (a bundled map's), or null: the emulator starts with it. */
  dock: Pose | null;
}

export async function bundledMaps(base = import.meta.env?.BASE_URL ?? '/'): Promise<BundledMap[]> {
  const r = await fetch(`${base}maps/index.json`);
  if (!r.ok) throw new Error(`maps/index.json could not be loaded (HTTP ${r.status})`);
  return ((await r.json()) as { maps: BundledMap[] }).maps;
}

export async function loadBundled(m: BundledMap, base = import.meta.env?.BASE_URL ?? '/'): Promise<FloorPlan> {
  const r = await fetch(`${base}maps/${m.file}`);
  if (!r.ok) throw new Error(`map ${m.file} could not be loaded (HTTP ${r.status})`);
  const plan = await decode(m.name, await r.blob(), m.mm_per_px, { x_mm: m.start_x_mm, y_mm: m.start_y_mm, heading_deg: 0 });
  return { ...plan, dock: dockOf(m) };
}

/** A bundled map's Home Base, when index.json gives all three numbers. */
export function dockOf(m: BundledMap): Pose | null {
  const { dock_x_mm: x, dock_y_mm: y, dock_heading_deg: th } = m;
  return typeof x === 'number' && typeof y === 'number' && typeof th === 'number' ? { x_mm: x, y_mm: y, heading_deg: th } : null;
}

/** The user's PNG: alpha 255 = wall, less = floor (the project's map convention). */
export async function loadOwn(file: File, mm_per_px: number, start: Pose | null): Promise<FloorPlan> {
  checkScale(mm_per_px);
  return decode(file.name, file, mm_per_px, start);
}

async function decode(name: string, blob: Blob, mm_per_px: number, start: Pose | null): Promise<FloorPlan> {
  // The size comes from the PNG header first: a file that claims too many pixels is refused unread.
  const claimed = await checkPngBlob(name, blob);
  let bitmap: ImageBitmap;
  try {
    bitmap = await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
  } catch {
    throw new Error(`${name} is not an image the browser can decode (a PNG is expected)`);
  }
  const { width, height } = bitmap;
  if (width !== claimed.width_px || height !== claimed.height_px) {
    bitmap.close();
    throw new Error(`${name} decoded to ${width}×${height} px, but its PNG header says ${claimed.width_px}×${claimed.height_px} px`);
  }
  const image = h('canvas');
  image.width = width;
  image.height = height;
  const ctx = image.getContext('2d', { willReadFrequently: true })!;
  ctx.drawImage(bitmap, 0, 0);
  const rgba = new Uint8Array(ctx.getImageData(0, 0, width, height).data.slice().buffer);
  return planFromRgba(name, rgba, width, height, mm_per_px, start);
}

/** A floor plan from RGBA in the map convention (alpha 255 = wall): the Physical layer's image and a
 *  start on open floor (the widest spot) unless one is given. Throws naming a plan the robot cannot use. */
export function planFromRgba(name: string, rgba: Uint8Array, width: number, height: number, mm_per_px: number, start: Pose | null): FloorPlan {
  const image = h('canvas');
  image.width = width;
  image.height = height;
  const ctx = image.getContext('2d', { willReadFrequently: true })!;
  const pixels = ctx.createImageData(width, height);
  // The Physical layer shows walls (alpha 255) light on the dark floor; open floor stays transparent.
  const d = pixels.data;
  d.set(rgba);
  for (let i = 0; i < d.length; i += 4) {
    const wall = d[i + 3] === 255;
    d[i] = d[i + 1] = d[i + 2] = wall ? 200 : 0;
    d[i + 3] = wall ? 255 : 0;
  }
  ctx.putImageData(pixels, 0, 0);
  if (!start) {
    const free = freeStart(rgba, width, height, mm_per_px);
    if (!free) throw new Error(`${name} has no open floor: every pixel is opaque (alpha 255 = wall; open floor needs alpha < 255)`);
    if (free.clearance_mm < ROBOT_RADIUS_MM) {
      throw new Error(
        `${name} at ${mm_per_px} mm/px has no open spot wide enough for the robot: the widest has ` +
          `${free.clearance_mm.toFixed(0)} mm to the nearest wall, the robot needs ${ROBOT_RADIUS_MM} mm. Check the scale.`,
      );
    }
    start = { x_mm: free.x_mm, y_mm: free.y_mm, heading_deg: 0 };
  }
  return { name, width_px: width, height_px: height, mm_per_px, rgba, image, start, dock: null };
}
