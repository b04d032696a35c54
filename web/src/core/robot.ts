// Typed facade over the WASM `Core` (h/control, core-rs/src/wasm/core.rs) and `Emulator` (h/emulator,
// core-rs/src/wasm/emulator.rs) for the workers. The generated glue is imported lazily so this module
// type-checks and loads even in a build where a class is missing; the error then names the class.
import type { CoreLike, CoreSettings, CoreSnapshot, EmulatorLike, EmulatorParams, ExplorationTiles, HeatTiles, Pose } from './types';
import { loadCore } from './load';

interface WasmCore {
  startup_bytes(): Uint8Array;
  on_serial_bytes(bytes: Uint8Array): void;
  tick(now_ms: number): Uint8Array;
  set_joystick(x: number, y: number): void;
  emergency_stop(): Uint8Array;
  disconnected?(): void;
  set_wall_clock_ms?(wall_ms: number): void;
  release_emergency_stop(): void;
  block_move(mm: number, mm_s: number): void;
  block_turn(deg: number, deg_s: number): void;
  snapshot_json(): string;
  heat_tiles_since(version: number): HeatTilesRaw;
  exploration_tiles_since?(version: number): HeatTilesRaw & { readonly known_cells: number };
  free(): void;
}

/** wasm-bindgen object: each getter copies out of WASM memory once; free() releases the Rust side. */
interface HeatTilesRaw {
  readonly version: number;
  readonly cell_mm: number;
  readonly tile_cells: number;
  readonly cols: Int32Array;
  readonly rows: Int32Array;
  readonly rgba: Uint8Array;
  free?(): void;
}

interface WasmEmulator {
  write(bytes: Uint8Array): void;
  advance(dt_ms: number): Uint8Array;
  true_pose(): string | Pose;
  state_json(): string;
  free(): void;
}

interface WasmModule {
  Core?: new (settings_json: string) => WasmCore;
  Emulator?: new (
    rgba: Uint8Array,
    width_px: number,
    height_px: number,
    mm_per_px: number,
    x_mm: number,
    y_mm: number,
    heading_deg: number,
    seed: number,
    noise: boolean,
  ) => WasmEmulator;
}

/** The shared loader (load.ts), seen through the shapes this facade relies on. */
async function wasm(): Promise<WasmModule> {
  return (await loadCore()) as unknown as WasmModule;
}

export async function createEmulator(m: EmulatorParams): Promise<EmulatorLike> {
  return emulatorFrom(await wasm(), m);
}

/** The facade over an already loaded module (Node tests load it with initSync). */
export function emulatorFrom(module: unknown, m: EmulatorParams): EmulatorLike {
  const mod = module as WasmModule;
  if (!mod.Emulator) throw new Error('this build of the core has no Emulator class (core-rs/src/wasm/emulator.rs)');
  const e = new mod.Emulator(m.rgba, m.width_px, m.height_px, m.mm_per_px, m.start.x_mm, m.start.y_mm, m.start.heading_deg, m.seed, m.noise);
  return {
    write: (b) => e.write(b),
    advance: (dt) => e.advance(dt),
    truePose: () => {
      const p = e.true_pose();
      return typeof p === 'string' ? (JSON.parse(p) as Pose) : p;
    },
    state: () => JSON.parse(e.state_json()) as Record<string, unknown>,
    free: () => e.free(),
  };
}

export async function createCore(settings: CoreSettings, startPose: Pose | null): Promise<CoreLike> {
  return coreFrom(await wasm(), settings, startPose);
}

export function coreFrom(module: unknown, settings: CoreSettings, startPose: Pose | null): CoreLike {
  const mod = module as WasmModule;
  if (!mod.Core) throw new Error('this build of the core has no Core class (core-rs/src/wasm/core.rs)');
  const c = new mod.Core(JSON.stringify({ ...settings, start_pose: startPose }));
  return {
    startupBytes: () => c.startup_bytes(),
    onSerialBytes: (b) => c.on_serial_bytes(b),
    tick: (now) => c.tick(now),
    setJoystick: (x, y) => c.set_joystick(x, y),
    emergencyStop: () => c.emergency_stop(),
    disconnected: () => c.disconnected?.(),
    setWallClock: (ms) => c.set_wall_clock_ms?.(ms),
    releaseEmergencyStop: () => c.release_emergency_stop(),
    blockMove: (mm, v) => c.block_move(mm, v),
    blockTurn: (deg, w) => c.block_turn(deg, w),
    snapshot: () => JSON.parse(c.snapshot_json()) as CoreSnapshot,
    heatTilesSince: (v) => splitTiles(c.heat_tiles_since(v)),
    ...(c.exploration_tiles_since
      ? {
          explorationTilesSince: (v: number): ExplorationTiles => {
            const raw = c.exploration_tiles_since!(v);
            const known_cells = raw.known_cells; // read before splitTiles frees the object
            return { ...splitTiles(raw), known_cells };
          },
        }
      : {}),
    free: () => c.free(),
    wasm: c, // the editors' task/settings commands (runtime/editor-messages.ts)
  };
}

function splitTiles(raw: HeatTilesRaw): HeatTiles {
  try {
    const cells = raw.tile_cells;
    const n = cells * cells * 4;
    const cols = raw.cols;
    const rows = raw.rows;
    const rgba = raw.rgba;
    const tiles = Array.from(cols, (col, i) => ({
      col,
      row: rows[i]!,
      rgba: new Uint8ClampedArray(rgba.slice(i * n, (i + 1) * n).buffer),
    }));
    return { version: raw.version, cell_mm: raw.cell_mm, tile_cells: cells, tiles };
  } finally {
    raw.free?.();
  }
}
