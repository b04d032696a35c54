// The TypeScript types shared by the Core facade (core/), the workers (runtime/), the transports
// (transport/) and the pages (ui/, labs/): the pose, the hand-written views of the Core's snapshot and
// tiles, the Core and emulator facades, and the byte-port message. It imports nothing, so every layer
// can use it without an import cycle. The snapshot interfaces stay together here: they are meant to be
// replaced by types generated from the Rust side.

export interface Pose {
  x_mm: number;
  y_mm: number;
  heading_deg: number;
}

// What the core worker needs from the Core (WASM, `web/src/core/robot.ts` adapts the generated class to
// this). Kept as an interface so the worker loop is tested in Node against a scripted core.

export type ControllerKind = 'block' | 'fluid' | 'emss';
export type TrackerKind = 'raw' | 'arc';

export interface CoreSettings {
  controller: ControllerKind;
  tracker: TrackerKind;
  /** Full OI mode: cliff and wheel-drop safety of the robot itself are off. Only on explicit request. */
  fullMode: boolean;
  /** The user's `{ config key: value }` overrides (the Settings Editor's, web/src/ui/editors/). */
  settings?: Record<string, unknown>;
  /** The robot is the emulator with noise off: the `auto` odometry calibration then applies none. */
  exactEncoders?: boolean;
}

export interface LogEntry {
  time_ms: number;
  level: 'info' | 'warning' | 'error' | 'collision' | 'mode';
  /** The wall clock (ms since the epoch) when it was logged, if known: what the History shows. */
  wall_ms?: number | null;
  /** Which part of the core spoke (core, controller, tracker, …). */
  source?: string;
  message: string;
}

/** The subset of the Core's snapshot the interface shows; unknown extra fields pass through. */
export interface CoreSnapshot {
  pose: Pose;
  wheels: { left_mm_s: number; right_mm_s: number };
  mode: string;
  emergency_stop: boolean;
  watchdog: { tripped: boolean; reason: string | null };
  sensors: Record<string, number | boolean>;
  log: LogEntry[];
  frames: number;
  [extra: string]: unknown;
}

/** Heat-map tiles that changed since a version: RGBA pixels, one per cell, ready for putImageData. */
export interface HeatTiles {
  version: number;
  cell_mm: number;
  tile_cells: number;
  tiles: { col: number; row: number; rgba: Uint8ClampedArray }[];
}

/** The Core's robot exploration map, changed tiles since a version, in the same shape as the heat tiles
 * (Unknown cells transparent), plus the number of known (Open, Seen-free, Obstacle) cells. */
export interface ExplorationTiles extends HeatTiles {
  known_cells: number;
}

export interface CoreLike {
  startupBytes(): Uint8Array;
  onSerialBytes(bytes: Uint8Array): void;
  tick(nowMs: number): Uint8Array;
  setJoystick(x: number, y: number): void;
  /** Returns the stop bytes to write at once (the next tick would send them too). */
  emergencyStop(): Uint8Array | void;
  /** The link is gone: the core logs it and holds the robot stopped. */
  disconnected?(): void;
  releaseEmergencyStop(): void;
  blockMove(distanceMm: number, speedMmS: number): void;
  blockTurn(angleDeg: number, speedDegS: number): void;
  snapshot(): CoreSnapshot;
  heatTilesSince(version: number): HeatTiles;
  /** Optional so a core build (or a test double) without the robot map still runs. */
  explorationTilesSince?(version: number): ExplorationTiles;
  /** The page's wall clock for the log's time stamps (the core's own clock is the worker's monotonic one). */
  setWallClock?(wall_ms: number): void;
  free(): void;
  /** The generated WASM object, for the editors' commands (runtime/editor-messages.ts). */
  wasm?: unknown;
}

/** What the emulator needs to start: the floor plan's pixels and scale, the start pose, seed and noise. */
export interface EmulatorParams {
  rgba: Uint8Array;
  width_px: number;
  height_px: number;
  mm_per_px: number;
  start: Pose;
  seed: number;
  noise: boolean;
}

export interface EmulatorLike {
  write(bytes: Uint8Array): void;
  advance(dtMs: number): Uint8Array;
  truePose(): Pose;
  state(): Record<string, unknown>;
  free(): void;
}

/** On the emulator's byte port: raw bytes both ways, or the end of the link. */
export type PortMessage = { type: 'bytes'; bytes: Uint8Array } | { type: 'unplugged'; reason: string };
