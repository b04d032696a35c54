// The recording's layout, the same as the headless recorder's (core-rs/sim/src/record/format.rs):
// topics, encodings, the JSON schemas (the files in core-rs/sim/recording/, read by both sides) and the
// payloads for Foxglove's well-known schemas. Frames: Foxglove's world is y up in metres, ours y down
// in millimetres; x_m = x_mm / 1000, y_m = −y_mm / 1000, yaw = heading (see format.rs).
import poseSchema from '../../../core-rs/sim/recording/foxglove.PoseInFrame.json?raw';
import logSchema from '../../../core-rs/sim/recording/foxglove.Log.json?raw';
import gridSchema from '../../../core-rs/sim/recording/foxglove.Grid.json?raw';
import imageSchema from '../../../core-rs/sim/recording/foxglove.CompressedImage.json?raw';
import startSchema from '../../../core-rs/sim/recording/emss.CoreStart.json?raw';
import inputSchema from '../../../core-rs/sim/recording/emss.CoreInput.json?raw';
import snapshotSchema from '../../../core-rs/sim/recording/emss.CoreSnapshot.json?raw';
import settingsSchema from '../../../core-rs/sim/recording/emss.Settings.json?raw';
import type { CoreSnapshot, Pose } from '../core/types';

export const FORMAT_VERSION = 1;
export const PROFILE = 'emss';
export const FRAME_ID = 'floor';

export const TOPIC = {
  start: '/core/start',
  rx: '/serial/rx',
  tx: '/serial/tx',
  tick: '/core/tick',
  input: '/core/input',
  snapshot: '/core/snapshot',
  pose: '/robot/tracked_pose',
  truePose: '/emulator/true_pose',
  log: '/log',
  settings: '/core/settings',
  mapExploration: '/maps/exploration',
  mapHeat: '/maps/heat',
  mapsBlob: '/maps/blob',
  camera: '/camera/image',
} as const;

export const ENCODING = { bytes: 'emss.serial', tick: 'emss.tick', maps: 'emss.maps', json: 'json' } as const;

/** Schema name → JSON schema text, for each JSON channel. */
export const SCHEMAS = {
  'foxglove.PoseInFrame': poseSchema,
  'foxglove.Log': logSchema,
  'foxglove.Grid': gridSchema,
  'foxglove.CompressedImage': imageSchema,
  'emss.CoreStart': startSchema,
  'emss.CoreInput': inputSchema,
  'emss.CoreSnapshot': snapshotSchema,
  'emss.Settings': settingsSchema,
} as const;
export type SchemaName = keyof typeof SCHEMAS;

/** Every channel: topic, encoding, schema (null: raw bytes with no schema). */
export const CHANNELS: readonly { topic: string; encoding: string; schema: SchemaName | null }[] = [
  { topic: TOPIC.start, encoding: ENCODING.json, schema: 'emss.CoreStart' },
  { topic: TOPIC.rx, encoding: ENCODING.bytes, schema: null },
  { topic: TOPIC.tx, encoding: ENCODING.bytes, schema: null },
  { topic: TOPIC.tick, encoding: ENCODING.tick, schema: null },
  { topic: TOPIC.input, encoding: ENCODING.json, schema: 'emss.CoreInput' },
  { topic: TOPIC.snapshot, encoding: ENCODING.json, schema: 'emss.CoreSnapshot' },
  { topic: TOPIC.pose, encoding: ENCODING.json, schema: 'foxglove.PoseInFrame' },
  { topic: TOPIC.truePose, encoding: ENCODING.json, schema: 'foxglove.PoseInFrame' },
  { topic: TOPIC.log, encoding: ENCODING.json, schema: 'foxglove.Log' },
  { topic: TOPIC.settings, encoding: ENCODING.json, schema: 'emss.Settings' },
  { topic: TOPIC.mapExploration, encoding: ENCODING.json, schema: 'foxglove.Grid' },
  { topic: TOPIC.mapHeat, encoding: ENCODING.json, schema: 'foxglove.Grid' },
  { topic: TOPIC.mapsBlob, encoding: ENCODING.maps, schema: null },
  { topic: TOPIC.camera, encoding: ENCODING.json, schema: 'foxglove.CompressedImage' },
];

/** The camera goes into a recording at this interval, as a JPEG of at most `CAMERA_MAX_PX` wide: about
 * 10 kB a still, 7 MB an hour on top of the recording's 18 MB (the budget is 50 MB an hour). */
export const CAMERA_EVERY_MS = 5000;
export const CAMERA_MAX_PX = 320;

/** A `foxglove.CompressedImage` of a JPEG still taken at `ns` (the recording's clock). */
export function compressedImage(ns: bigint, jpeg: Uint8Array): unknown {
  return { timestamp: stamp(ns), frame_id: 'camera', data: toBase64(jpeg), format: 'jpeg' };
}

/** Grid cells are at least this large (heat's 10 mm cells pooled, the most of each block); format.rs's. */
export const GRID_MIN_CELL_MM = 50;

export const SNAPSHOT_EVERY_MS = 250;
/** The snapshot's task (state, progress, figures) is refreshed this often, and at every change of the
 * task list or of the running state (recording/journal.ts). */
export const TASKS_EVERY_MS = 10_000;
export const MAPS_EVERY_MS = 30_000;

/** What `/core/start` holds: the Core's constructor JSON and, mid-session, the maps it had. */
export interface StartRecord {
  format: number;
  source: string;
  config: Record<string, unknown>;
  /** EMSSMAPS blob, base64; '' for none. */
  maps: string;
  mid_session: boolean;
  /** The floor plan the session ran on, when it was a bundled one (the replay shows it). */
  map?: { name: string } | null;
}

/** One `/core/input`: a call into the Core by the wasm Core's method name. */
export interface InputRecord {
  op: string;
  args: unknown[];
}

export function tickPayload(nowMs: number, wallMs: number | null): Uint8Array {
  const b = new Uint8Array(16);
  const v = new DataView(b.buffer);
  v.setFloat64(0, nowMs, true);
  v.setFloat64(8, wallMs ?? Number.NaN, true);
  return b;
}

export function parseTick(b: Uint8Array): { nowMs: number; wallMs: number | null } | null {
  if (b.length !== 16) return null;
  const v = new DataView(b.buffer, b.byteOffset, 16);
  const wall = v.getFloat64(8, true);
  return { nowMs: v.getFloat64(0, true), wallMs: Number.isFinite(wall) ? wall : null };
}

function stamp(ns: bigint): { sec: number; nsec: number } {
  return { sec: Number(ns / 1_000_000_000n), nsec: Number(ns % 1_000_000_000n) };
}

export function poseInFrame(ns: bigint, p: Pose): object {
  const half = (p.heading_deg * Math.PI) / 360;
  return {
    timestamp: stamp(ns),
    frame_id: FRAME_ID,
    pose: { position: { x: p.x_mm / 1000, y: -p.y_mm / 1000, z: 0 }, orientation: { x: 0, y: 0, z: Math.sin(half), w: Math.cos(half) } },
  };
}

type LogEntry = CoreSnapshot['log'][number];

export function logMessage(ns: bigint, e: LogEntry): object {
  const level = e.level === 'error' ? 4 : e.level === 'warning' || e.level === 'collision' ? 3 : 2;
  return { timestamp: stamp(ns), level, message: e.message, name: e.source, file: '', line: 0 };
}

export interface BlobMap {
  tag: string;
  cell_mm: number;
  channels: number;
  side: number;
  tiles: { col: number; row: number; cells: Uint8Array }[];
}

/** The maps of an EMSSMAPS blob (engine/src/maps/blob.rs); null for one that does not read. */
export function parseMapsBlob(b: Uint8Array): BlobMap[] | null {
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const text = (at: number, n: number): string => String.fromCharCode(...b.subarray(at, at + n));
  try {
    if (text(0, 8) !== 'EMSSMAPS') return null;
    const sections = v.getUint16(10, true);
    let at = 12;
    const out: BlobMap[] = [];
    for (let s = 0; s < sections; s++) {
      const tag = text(at, 4);
      const cell_mm = v.getFloat64(at + 4, true);
      const channels = v.getUint16(at + 20, true);
      const side = v.getUint16(at + 22, true);
      const count = v.getUint32(at + 24, true);
      at += 28;
      const cells = channels * side * side;
      const tiles: BlobMap['tiles'] = [];
      for (let i = 0; i < count; i++) {
        if (at + 16 + cells > b.length) return null;
        tiles.push({ col: v.getInt32(at, true), row: v.getInt32(at + 4, true), cells: b.subarray(at + 16, at + 16 + cells) });
        at += 16 + cells;
      }
      out.push({ tag, cell_mm, channels, side, tiles });
    }
    return out;
  } catch {
    return null;
  }
}

/** The maps of bare blob sections (the wasm Core's `exploration_section`), read as a one-section blob. */
export function parseMapsSections(sections: Uint8Array, count = 1): BlobMap[] | null {
  const b = new Uint8Array(12 + sections.length);
  b.set(new TextEncoder().encode('EMSSMAPS'));
  new DataView(b.buffer).setUint16(8, 1, true);
  new DataView(b.buffer).setUint16(10, count, true);
  b.set(sections, 12);
  return parseMapsBlob(b);
}

/** A blob map as `foxglove.Grid`, rows flipped so y points up (format.rs's `grid_message`); null when empty. */
export function gridMessage(ns: bigint, m: BlobMap): object | null {
  if (!m.tiles.length) return null;
  let minC = Infinity, maxC = -Infinity, minR = Infinity, maxR = -Infinity;
  for (const t of m.tiles) {
    minC = Math.min(minC, t.col);
    maxC = Math.max(maxC, t.col);
    minR = Math.min(minR, t.row);
    maxR = Math.max(maxR, t.row);
  }
  const { side, channels: ch } = m;
  const pool = Math.max(1, Math.ceil(GRID_MIN_CELL_MM / m.cell_mm));
  const cols = Math.ceil(((maxC - minC + 1) * side) / pool);
  const rows = Math.ceil(((maxR - minR + 1) * side) / pool);
  const data = new Uint8Array(cols * rows * ch);
  for (const t of m.tiles) {
    for (let c = 0; c < ch; c++) {
      for (let y = 0; y < side; y++) {
        const outRow = rows - 1 - Math.floor(((t.row - minR) * side + y) / pool);
        for (let x = 0; x < side; x++) {
          const at = (outRow * cols + Math.floor(((t.col - minC) * side + x) / pool)) * ch + c;
          data[at] = Math.max(data[at]!, t.cells[c * side * side + y * side + x]!);
        }
      }
    }
  }
  const names = m.tag === 'HEAT' ? ['open', 'collision'] : ['state'];
  const cellM = m.cell_mm / 1000;
  const bottomM = -(minR * side * cellM + rows * pool * cellM);
  return {
    timestamp: stamp(ns),
    frame_id: FRAME_ID,
    pose: { position: { x: minC * side * cellM, y: bottomM, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
    column_count: cols,
    cell_size: { x: cellM * pool, y: cellM * pool },
    row_stride: cols * ch,
    cell_stride: ch,
    fields: Array.from({ length: ch }, (_, i) => ({ name: names[i] ?? 'value', offset: i, type: 1 })),
    data: toBase64(data),
  };
}

export function toBase64(b: Uint8Array): string {
  let s = '';
  const STEP = 0x8000;
  for (let i = 0; i < b.length; i += STEP) s += String.fromCharCode(...b.subarray(i, i + STEP));
  return btoa(s);
}

export function fromBase64(s: string): Uint8Array {
  const t = atob(s);
  const out = new Uint8Array(t.length);
  for (let i = 0; i < t.length; i++) out[i] = t.charCodeAt(i);
  return out;
}
