// The recorder's taps in the core worker: a Core wrapper that writes down every call into the Core
// (the rx bytes, ticks with their times, commands, the editors' task and settings calls) the moment it
// is made, and a Transport wrapper for the bytes that go out. Installed at every connect; they write
// only while `hub.recorder` is set, so recording can start and stop at any time.
import type { CoreLike, RobotCore } from '../core/robot';
import type { WasmCore } from '../core/load';
import type { CoreSnapshot } from '../core/types';
import type { Transport } from '../transport/transport';
import type { SessionRecorder } from './writer';

export interface RecordingHub {
  recorder: SessionRecorder | null;
  now(): number;
}

/** The generated Core's methods the editors call that change the Core (runtime/editor-messages.ts). */
export const JOURNALED_WASM_METHODS = new Set([
  'add_task',
  'remove_task',
  'move_task',
  'start_tasks',
  'stop_tasks',
  'clear_tasks',
  'set_setting',
  'import_settings_json',
  'reset_all_settings',
  'dock_now',
]);

type Journaled = CoreLike & Pick<RobotCore, 'exportMaps' | 'importMaps'>;

export class JournalingCore implements Journaled {
  private wallMs: number | null = null;
  private wasmProxy: WasmCore | null = null;
  /** The last snapshot the loop took (a mid-session recording starts from its pose). */
  lastSnapshot: CoreSnapshot | null = null;

  constructor(
    readonly inner: RobotCore,
    private readonly hub: RecordingHub,
  ) {}

  private record(op: string, args: unknown[]): void {
    this.hub.recorder?.input(this.hub.now(), op, args);
  }

  startupBytes(): Uint8Array {
    this.record('startup_bytes', []);
    return this.inner.startupBytes();
  }
  onSerialBytes(bytes: Uint8Array): void {
    this.hub.recorder?.rx(this.hub.now(), bytes);
    this.inner.onSerialBytes(bytes);
  }
  setWallClock(wallMs: number): void {
    this.wallMs = wallMs;
    this.inner.setWallClock(wallMs);
  }
  tick(nowMs: number): Uint8Array {
    // The wall clock given just before travels with the tick (the loop always pairs them).
    this.hub.recorder?.tick(nowMs, this.wallMs);
    this.wallMs = null;
    return this.inner.tick(nowMs);
  }
  setJoystick(x: number, y: number): void {
    this.record('set_joystick', [x, y]);
    this.inner.setJoystick(x, y);
  }
  emergencyStop(): Uint8Array {
    this.record('emergency_stop', []);
    return this.inner.emergencyStop();
  }
  releaseEmergencyStop(): void {
    this.record('release_emergency_stop', []);
    this.inner.releaseEmergencyStop();
  }
  blockMove(distanceMm: number, speedMmS: number): void {
    this.record('block_move', [distanceMm, speedMmS]);
    this.inner.blockMove(distanceMm, speedMmS);
  }
  blockTurn(angleDeg: number, speedDegS: number): void {
    this.record('block_turn', [angleDeg, speedDegS]);
    this.inner.blockTurn(angleDeg, speedDegS);
  }
  disconnected(): void {
    this.record('disconnected', []);
    this.inner.disconnected();
  }
  stopMotion(): void {
    this.record('stop_motion', []);
    this.inner.stopMotion();
  }
  snapshot(): CoreSnapshot {
    const s = this.inner.snapshot();
    this.lastSnapshot = s;
    const rec = this.hub.recorder;
    if (rec) {
      const now = this.hub.now();
      rec.snapshot(now, s, () => currentTask(this.inner.wasm));
      if (rec.mapsDue(now)) rec.explorationMap(now, this.inner.wasm.exploration_section());
    }
    return s;
  }
  heatTilesSince(version: number): ReturnType<RobotCore['heatTilesSince']> {
    return this.inner.heatTilesSince(version);
  }
  explorationTilesSince(version: number): ReturnType<RobotCore['explorationTilesSince']> {
    return this.inner.explorationTilesSince(version);
  }
  exportMaps(): Uint8Array {
    return this.inner.exportMaps();
  }
  importMaps(blob: Uint8Array): void {
    this.inner.importMaps(blob);
  }
  faultInjectionPanic(message: string): void {
    this.inner.faultInjectionPanic(message);
  }
  takePanicMessage(): string | null {
    return this.inner.takePanicMessage();
  }
  free(): void {
    this.inner.free();
  }

  /** The generated Core for the editors, with its state-changing calls written down first. */
  get wasm(): WasmCore {
    this.wasmProxy ??= new Proxy(this.inner.wasm, {
      get: (target, key, receiver) => {
        const v = Reflect.get(target, key, receiver) as unknown;
        if (typeof v !== 'function') return v;
        const fn = v as (...a: unknown[]) => unknown;
        if (typeof key === 'string' && JOURNALED_WASM_METHODS.has(key)) {
          return (...args: unknown[]) => {
            this.record(key, args);
            return fn.apply(target, args);
          };
        }
        return fn.bind(target);
      },
    });
    return this.wasmProxy;
  }
}

/** The running task (or the last in the list) with its phase, for the snapshot channel. */
function currentTask(wasm: WasmCore): unknown {
  try {
    const list = JSON.parse(wasm.tasks_json()) as { state?: string }[];
    return list.find((t) => t.state === 'Running') ?? list[list.length - 1] ?? null;
  } catch {
    return null;
  }
}

/** The transport with the bytes written to the robot recorded first. */
export class TappedTransport implements Transport {
  constructor(
    private readonly inner: Transport,
    private readonly hub: RecordingHub,
  ) {}
  open(): Promise<void> {
    return this.inner.open();
  }
  write(bytes: Uint8Array): Promise<void> {
    this.hub.recorder?.tx(this.hub.now(), bytes);
    return this.inner.write(bytes);
  }
  onBytes(cb: (b: Uint8Array) => void): void {
    this.inner.onBytes(cb);
  }
  onDisconnect(cb: (reason: string) => void): void {
    this.inner.onDisconnect(cb);
  }
  close(): Promise<void> {
    return this.inner.close();
  }
  onNotice(cb: (message: string) => void): void {
    this.inner.onNotice?.(cb);
  }
}
