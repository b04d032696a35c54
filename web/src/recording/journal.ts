// The recorder's taps in the core worker: a Core wrapper that writes down every call into the Core
// (the rx bytes, ticks with their times, commands, the editors' task and settings calls) the moment it
// is made, and a Transport wrapper for the bytes that go out. Installed at every connect; they write
// only while `hub.journal` is set, so recording can start and stop at any time. They only append to
// the journal's batch (recording/batch.ts); the file is written in the recording worker. A journal
// that throws ends the recording (`hub.failed`), never the Core's call it taps.
import type { CoreLike, RobotCore } from '../core/robot';
import { fromCoreJson, type WasmCore } from '../core/load';
import type { CoreSnapshot } from '../core/types';
import type { Transport } from '../transport/transport';
import { SNAPSHOT_EVERY_MS, MAPS_EVERY_MS, TASKS_EVERY_MS } from './format';
import type { EventJournal } from './batch';

export interface RecordingHub {
  journal: EventJournal | null;
  now(): number;
  /** The journal threw: the recording ends with this error, the Core goes on. */
  failed(e: unknown): void;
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

/** Serial bytes into the journal (rx: from the robot, tx: to it) at `atMs` (the hub's clock when the
 * caller has no reading of its own); a journal that throws ends the recording. */
function journalSerial(hub: RecordingHub, tx: boolean, bytes: Uint8Array, atMs?: number): void {
  const j = hub.journal;
  if (!j) return;
  try {
    if (tx) j.tx(atMs ?? hub.now(), bytes);
    else j.rx(atMs ?? hub.now(), bytes);
  } catch (e) {
    hub.failed(e);
  }
}

type Journaled = CoreLike & Pick<RobotCore, 'exportMaps' | 'importMaps'>;

export class JournalingCore implements Journaled {
  private wallMs: number | null = null;
  private wasmProxy: WasmCore | null = null;
  private nextSnapshotMs = -Infinity;
  private nextMapsMs = Infinity;
  private nextTasksMs = -Infinity;
  /** What decides a fresh task list: a task or settings call since the last, `task_running` flipping. */
  private tasksStale = true;
  private taskRunning: boolean | null = null;
  /** The last snapshot the loop took (a mid-session recording starts from its pose). */
  lastSnapshot: CoreSnapshot | null = null;

  constructor(
    readonly inner: RobotCore,
    private readonly hub: RecordingHub,
  ) {}

  private record(op: string, args: unknown[]): void {
    const j = this.hub.journal;
    if (!j) return;
    try {
      j.input(this.hub.now(), op, args);
    } catch (e) {
      this.hub.failed(e);
    }
  }

  /** A recording starts now: its first snapshot at once, the robot map in 30 s. */
  journalStarted(nowMs: number): void {
    this.nextSnapshotMs = -Infinity;
    this.nextMapsMs = nowMs + MAPS_EVERY_MS;
    this.nextTasksMs = -Infinity;
  }

  /** Whether a due snapshot takes a fresh task list: `tasks_json` costs the Core's thread more than a
   * tick (~0.1 ms: code this rarely run stays in the engine's baseline tier), so it is taken when
   * something changed, else every 10 s while a task runs (its progress and figures move; an idle
   * list does not); the writer repeats the last one in the snapshots between. */
  private tasksDue(nowMs: number, s: CoreSnapshot): boolean {
    const changed = this.tasksStale || s.task_running !== this.taskRunning;
    if (!changed && (!s.task_running || nowMs < this.nextTasksMs)) return false;
    this.tasksStale = false;
    this.taskRunning = s.task_running;
    this.nextTasksMs = nowMs + TASKS_EVERY_MS;
    return true;
  }

  startupBytes(): Uint8Array {
    this.record('startup_bytes', []);
    return this.inner.startupBytes();
  }
  /** `atMs`: the loop's own reading of its clock (the hub's) when the bytes arrived. A clock read costs
   * a Chromium worker ~0.4 µs, as much as the journal's append, and chunks come several a tick. */
  onSerialBytes(bytes: Uint8Array, atMs?: number): void {
    journalSerial(this.hub, false, bytes, atMs);
    this.inner.onSerialBytes(bytes);
  }
  setWallClock(wallMs: number): void {
    this.wallMs = wallMs;
    this.inner.setWallClock(wallMs);
  }
  tick(nowMs: number): Uint8Array {
    // The wall clock given just before travels with the tick (the loop always pairs them).
    const j = this.hub.journal;
    if (j) {
      try {
        j.tick(nowMs, this.wallMs);
      } catch (e) {
        this.hub.failed(e);
      }
    }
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
    const j = this.hub.journal;
    if (!j) return (this.lastSnapshot = this.inner.snapshot());
    // RobotCore.snapshot's own two steps, so the text goes to the writer as it is (it parses it there).
    const json = this.inner.wasm.snapshot_json();
    const s = fromCoreJson<CoreSnapshot>(json);
    this.lastSnapshot = s;
    const now = this.hub.now();
    const due = now >= this.nextSnapshotMs;
    // Every snapshot's log entries go in; the snapshot itself at 4 Hz.
    if (!due && !s.log.length && now < this.nextMapsMs) return s;
    try {
      if (due) this.nextSnapshotMs = now + SNAPSHOT_EVERY_MS;
      if (due || s.log.length) j.snapshot(now, { json, due, tasks: due && this.tasksDue(now, s) ? this.inner.wasm.tasks_json() : null });
      if (now >= this.nextMapsMs) {
        this.nextMapsMs = now + MAPS_EVERY_MS;
        j.explorationMap(now, this.inner.wasm.exploration_section());
      }
    } catch (e) {
      this.hub.failed(e);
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
            this.tasksStale = true;
            return fn.apply(target, args);
          };
        }
        return fn.bind(target);
      },
    });
    return this.wasmProxy;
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
    journalSerial(this.hub, true, bytes);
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
