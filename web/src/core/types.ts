// The TypeScript types shared by the core facades (core/), the workers (runtime/), the transports
// (transport/) and the pages (ui/, labs/). What the core answers as JSON is declared from the Rust
// structs themselves (ts-rs, core/rust-types/, regenerated and checked by `cargo test -p emss-wasm`)
// and only re-exported here; the rest is page-side: the Core's settings as the page sends them, the
// tiles after the facade split them, the emulator's start parameters and the byte-port message.
// It imports only the generated declarations, so every layer can use it without an import cycle.
import type { RobotModel } from './models';
import type { LogEntry as CoreLogEntry } from './rust-types/LogEntry';

export type { Pose } from './rust-types/Pose';
export type { WheelSpeeds } from './rust-types/WheelSpeeds';
export type { CoreSnapshot } from './rust-types/CoreSnapshot';
export type { WatchdogView } from './rust-types/WatchdogView';
export type { BlockView } from './rust-types/BlockView';
export type { LogLevel } from './rust-types/LogLevel';
export type { ControllerKind } from './rust-types/ControllerKind';
export type { TrackerKind } from './rust-types/TrackerKind';
export type { EmssMode } from './rust-types/EmssMode';
export type { TaskInfo } from './rust-types/TaskInfo';
export type { TaskSpec } from './rust-types/TaskSpec';
export type { ParamSpec } from './rust-types/ParamSpec';
export type { ParamKind } from './rust-types/ParamKind';
export type { NavPreview } from './rust-types/NavPreview';
export type { BatteryView } from './rust-types/BatteryView';
export type { CoreLogEntry };

import type { ControllerKind } from './rust-types/ControllerKind';
import type { TrackerKind } from './rust-types/TrackerKind';
import type { Pose } from './rust-types/Pose';

/** A line of the History: one of the Core's log entries, or one the page writes itself (no `seq`). */
export type LogEntry = Pick<CoreLogEntry, 'time_ms' | 'level' | 'message'> & Partial<Pick<CoreLogEntry, 'wall_ms' | 'source'>>;

export interface CoreSettings {
  controller: ControllerKind;
  tracker: TrackerKind;
  /** Full OI mode: cliff and wheel-drop safety of the robot itself are off. Only on explicit request. */
  fullMode: boolean;
  /** The user's `{ config key: value }` overrides (the Settings Editor's, web/src/ui/editors/). */
  settings?: Record<string, unknown>;
  /** The robot is the emulator with noise off: the `auto` odometry calibration then applies none. */
  exactEncoders?: boolean;
  /** Which robot: the original Create (default) or the Create 2 (core/models.ts). */
  model?: RobotModel;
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

/** What the emulator needs to start: the floor plan's pixels and scale, the start pose, seed and noise,
 * the battery's starting charge and the Home Base (its emitter; none when null). */
export interface EmulatorParams {
  rgba: Uint8Array;
  width_px: number;
  height_px: number;
  mm_per_px: number;
  start: Pose;
  seed: number;
  noise: boolean;
  /** 0…3000 mAh; the emulator refuses anything else, naming the value. Absent: its default. */
  initial_charge_mah?: number;
  dock?: Pose | null;
  /** The robot to emulate (default the original Create). */
  model?: RobotModel;
}

/**
 * On the emulator's byte port: raw bytes both ways, the end of the link, or (once, from the emulator)
 * that the emulated robot is powered and listening.
 */
export type PortMessage = { type: 'bytes'; bytes: Uint8Array } | { type: 'unplugged'; reason: string } | { type: 'ready' };
