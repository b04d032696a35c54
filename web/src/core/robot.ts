// Typed facade over the core's robot side for the workers: the WASM `Core` (core-rs/wasm/src/core.rs)
// and the emulated Create, `Emulator` (core-rs/wasm/src/emulator.rs). The generated classes are typed
// by their own `.d.ts` (core/load.ts); this file gives them the page's names and shapes: JSON parsed
// into the types generated from the Rust structs, tile batches split into one image per tile.
import { fromCoreJson, loadCore, type ExplorationTileBatch, type TileBatch, type Wasm, type WasmCore, type WasmEmulator } from './load';
import type { CoreSettings, CoreSnapshot, EmulatorParams, ExplorationTiles, HeatTiles, Pose } from './types';

/** The Core in the core worker. Call `free()` when done (it owns WASM memory). */
export class RobotCore {
  /** The generated object itself, for the editors' task and settings commands (runtime/editor-messages.ts). */
  readonly wasm: WasmCore;

  constructor(
    private readonly module: Wasm,
    /** The page's settings, or a recording's constructor JSON (recording/format.ts `StartRecord`). */
    settings: CoreSettings | Record<string, unknown>,
    startPose: Pose | null,
  ) {
    this.wasm = new module.Core(JSON.stringify({ ...settings, start_pose: startPose }));
  }

  /** After a trap: the Rust panic's message and location, if the trap was a panic (once). */
  takePanicMessage(): string | null {
    return this.module.take_panic_message() ?? null;
  }
  /** Test-only fault injection (the core worker calls it only in development builds and tests): a Rust panic. */
  faultInjectionPanic(message: string): void {
    this.module.fault_injection_panic(message);
  }
  /** The link was lost: cancel the joystick, a block move and a running task (no emergency stop). */
  stopMotion(): void {
    this.wasm.stop_motion();
  }

  startupBytes(): Uint8Array {
    return this.wasm.startup_bytes();
  }
  onSerialBytes(bytes: Uint8Array): void {
    this.wasm.on_serial_bytes(bytes);
  }
  tick(nowMs: number): Uint8Array {
    return this.wasm.tick(nowMs);
  }
  setJoystick(x: number, y: number): void {
    this.wasm.set_joystick(x, y);
  }
  /** Returns the stop bytes to write at once (the next tick would send them too). */
  emergencyStop(): Uint8Array {
    return this.wasm.emergency_stop();
  }
  /** The link is gone: the core logs it and holds the robot stopped. */
  disconnected(): void {
    this.wasm.disconnected();
  }
  releaseEmergencyStop(): void {
    this.wasm.release_emergency_stop();
  }
  blockMove(distanceMm: number, speedMmS: number): void {
    this.wasm.block_move(distanceMm, speedMmS);
  }
  blockTurn(angleDeg: number, speedDegS: number): void {
    this.wasm.block_turn(angleDeg, speedDegS);
  }
  /** The page's wall clock for the log's time stamps (the core's own clock is the worker's monotonic one). */
  setWallClock(wallMs: number): void {
    this.wasm.set_wall_clock_ms(wallMs);
  }
  snapshot(): CoreSnapshot {
    return fromCoreJson<CoreSnapshot>(this.wasm.snapshot_json());
  }
  heatTilesSince(version: number): HeatTiles {
    return splitTiles(this.wasm.heat_tiles_since(version));
  }
  explorationTilesSince(version: number): ExplorationTiles {
    const raw: ExplorationTileBatch = this.wasm.exploration_tiles_since(version);
    return { ...splitTiles(raw), known_cells: raw.known_cells };
  }
  /** The heat map and the robot map as one binary blob (saved with the session). */
  exportMaps(): Uint8Array {
    return this.wasm.export_maps();
  }
  /** Puts back maps from `exportMaps`, all or nothing; throws an Error naming what is wrong with a bad blob. */
  importMaps(blob: Uint8Array): void {
    this.wasm.import_maps(blob);
  }
  free(): void {
    this.wasm.free();
  }
}

/**
 * What the worker loop needs of the Core (runtime/core-loop.ts): the facade's own methods, so the loop
 * is tested in Node against a scripted core; the last three are optional for such a double.
 */
export type CoreLike = Pick<
  RobotCore,
  'startupBytes' | 'tick' | 'setJoystick' | 'releaseEmergencyStop' | 'blockMove' | 'blockTurn' | 'snapshot' | 'heatTilesSince' | 'free'
> &
  Partial<Pick<RobotCore, 'disconnected' | 'explorationTilesSince' | 'setWallClock' | 'wasm' | 'takePanicMessage' | 'stopMotion'>> & {
    /** The stop bytes to write at once, or nothing (the next tick sends them). */
    emergencyStop(): Uint8Array | void;
    /** `atMs`: when the bytes arrived by the loop's clock, for a recording's journal (the Core has no use for it). */
    onSerialBytes(bytes: Uint8Array, atMs?: number): void;
  };

/** The emulator's own starting charge when the page names none (EmulatorConfig's default), mAh. */
export const DEFAULT_CHARGE_MAH = 2700;

/** The emulated Create in the emulator worker. Call `free()` when done. */
export class RobotEmulator {
  private readonly emu: WasmEmulator;

  constructor(module: Wasm, m: EmulatorParams) {
    const charge = m.initial_charge_mah ?? DEFAULT_CHARGE_MAH;
    this.emu = new module.Emulator(m.rgba, m.width_px, m.height_px, m.mm_per_px, m.start.x_mm, m.start.y_mm, m.start.heading_deg, m.seed, m.noise, charge, m.model ?? 'create');
    if (m.dock) {
      try {
        this.setHomeBase(m.dock);
      } catch (e) {
        this.emu.free();
        throw e;
      }
    }
  }

  /** Puts the Home Base down or moves it (floor frame); throws the emulator's message for a bad spot. */
  setHomeBase(p: Pose): void {
    this.emu.set_home_base(p.x_mm, p.y_mm, p.heading_deg);
  }
  removeHomeBase(): void {
    this.emu.remove_home_base();
  }
  /** The Home Base's emitter (floor frame), or null. */
  homeBase(): Pose | null {
    return fromCoreJson<Pose | null>(this.emu.home_base_json());
  }

  write(bytes: Uint8Array): void {
    this.emu.write(bytes);
  }
  advance(dtMs: number): Uint8Array {
    return this.emu.advance(dtMs);
  }
  /** The ground truth, not what odometry says. */
  truePose(): Pose {
    return fromCoreJson<Pose>(this.emu.true_pose());
  }
  /** Everything readable (the emulator's `EmulatorState`): mode, pose, wheels, bumps, battery, … */
  state(): Record<string, unknown> {
    return fromCoreJson<Record<string, unknown>>(this.emu.state_json());
  }
  free(): void {
    this.emu.free();
  }
}

/** What the emulator worker and the tests use of the emulator. */
export type EmulatorLike = Pick<RobotEmulator, 'write' | 'advance' | 'truePose' | 'state' | 'free'>;

export async function createEmulator(m: EmulatorParams): Promise<RobotEmulator> {
  return new RobotEmulator(await loadCore(), m);
}

/** The facade over an already loaded module (Node tests load it with initSync). */
export function emulatorFrom(module: Wasm, m: EmulatorParams): RobotEmulator {
  return new RobotEmulator(module, m);
}

export async function createCore(settings: CoreSettings, startPose: Pose | null): Promise<RobotCore> {
  return new RobotCore(await loadCore(), settings, startPose);
}

/** A Core created from a recording's constructor JSON (its `start_pose` included), for a replay. */
export async function createCoreFromConfig(config: Record<string, unknown>): Promise<RobotCore> {
  return new RobotCore(await loadCore(), config, startPoseOf(config));
}

/** The `start_pose` of a Core's constructor JSON, or null. */
export function startPoseOf(config: Record<string, unknown>): Pose | null {
  const p = config.start_pose as Partial<Pose> | null | undefined;
  return p && typeof p.x_mm === 'number' && typeof p.y_mm === 'number' && typeof p.heading_deg === 'number' ? { x_mm: p.x_mm, y_mm: p.y_mm, heading_deg: p.heading_deg } : null;
}

export function coreFrom(module: Wasm, settings: CoreSettings | Record<string, unknown>, startPose: Pose | null): RobotCore {
  return new RobotCore(module, settings, startPose);
}

/** One image per tile out of the core's batch (`rgba` holds them back to back). */
function splitTiles(raw: TileBatch): HeatTiles {
  const cells = raw.tile_cells;
  const n = cells * cells * 4;
  const rows = raw.rows;
  const rgba = raw.rgba;
  const tiles = Array.from(raw.cols, (col, i) => ({
    col,
    row: rows[i]!,
    rgba: new Uint8ClampedArray(rgba.slice(i * n, (i + 1) * n).buffer),
  }));
  return { version: raw.version, cell_mm: raw.cell_mm, tile_cells: cells, tiles };
}
