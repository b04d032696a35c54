// The page's side of the runtime: starts the core worker (and the emulator worker), pulls one frame per
// displayed frame, and keeps what the viewports and panels draw. Nothing here decides how the robot moves.
import type { CoreSettings, CoreSnapshot, Pose } from '../../core/types';
import type { FromCore, FromEmulator, LinkState, ReplaySpeed, SerialTraffic, TickStats, ToCore, ToEmulator } from '../../runtime/messages';
import type { TransportErrorKind } from '../../transport/transport';
import type { PortInfo } from '../../transport/webserial';
import type { FloorPlan } from './maps';
import type { SavedMaps } from './saved-session';
import { HeatStore } from './viewport/heat-store';
import { STOP_BYTES } from '../../transport/transport';
import { findGrantedPort, CREATE_SERIAL_OPTIONS } from '../../transport/webserial';
import { isEditorReply, type FromCoreEditor, type ToCoreEditor } from '../../runtime/editor-messages';
import { h } from '../dom';
import { robotModel } from '../../core/models';

/** How long the page waits for the core worker's maps blob before saving with the last one. */
export const MAPS_REPLY_MS = 1000;
/** The page warns when the core worker has not answered a frame request for this long. */
export const WORKER_STALL_MS = 1500;
/**
 * A worker whose heartbeat (every HEARTBEAT_MS) has been silent this long is hung — provided the page
 * itself drew at least HANG_MIN_PAGE_FRAMES frames meanwhile (40 fps), so a machine that starves every
 * thread is not taken for a hung worker (the frame-reply check above is the slower fallback).
 */
export const WORKER_HANG_MS = 300;
const HANG_MIN_PAGE_FRAMES = 12;
/** …and the page drew at least this many frames while waiting (about half a second at 60 Hz). */
const STALL_MIN_PAGE_FRAMES = 30;
const PATH_STEP_MM = 20;
const PATH_MAX_POINTS = 20_000;

export interface SessionEvents {
  link(state: LinkState, kind: TransportErrorKind | undefined, message: string | undefined): void;
  frame(snapshot: CoreSnapshot | null, serial: SerialTraffic, stats: TickStats): void;
  stalled(ms: number): void;
  notice(level: 'info' | 'warning' | 'error', message: string): void;
}

export class Session {
  link: LinkState = 'idle';
  snapshot: CoreSnapshot | null = null;
  truth: Pose | null = null;
  emulatorState: Record<string, unknown> | null = null;
  /** Where the emulator's Home Base stands (floor frame), as its worker last said; null without one. */
  emulatorBase: Pose | null = null;
  plan: FloorPlan | null = null;
  readonly heat = new HeatStore((width, height) => Object.assign(h('canvas'), { width, height }));
  /** The robot's exploration map (the Core's, fed from its senses), kept like the heat tiles. */
  readonly exploration = new HeatStore((width, height) => Object.assign(h('canvas'), { width, height }));
  /** Known cells of the robot's map at the last frame (the e2e test and the status read it). */
  explorationKnownCells = 0;
  readonly path: [number, number][] = [];
  stats: TickStats = { ticks: 0, recent_ms: [], recent_frame_ms: [] };
  private core: Worker;
  private emulator: Worker | null = null;
  private waitingSince = 0;
  /** When the worker's last heartbeat arrived (0 before the first), and the page frames drawn since. */
  private lastAliveMs = 0;
  private pageFramesSinceAlive = 0;
  private framesWaited = 0;
  private serialInfo: PortInfo | null = null;
  /** The baud the serial link was opened at (the chosen robot model's), for the page-side stop. */
  private serialBaud: number = CREATE_SERIAL_OPTIONS.baudRate;
  private kind: 'emulator' | 'serial' | null = null;
  /** The number of the latest connect or replay sent to the core worker (its link states carry it). */
  private connection = 0;
  /** The Core's maps as last fetched (saved with the session; a restored session's until the Core changes them). */
  maps: SavedMaps | null = null;
  private mapsWaiters: ((blob: Uint8Array | null) => void)[] = [];
  private nextBaseId = 1;
  private readonly baseWaiters = new Map<number, (r: { ok: boolean; error?: string }) => void>();
  /** The editors' replies (web/src/ui/editors/editor-client.ts). */
  onEditorReply: ((m: FromCoreEditor) => void) | null = null;
  /** The recorder's state and file pieces, and the replay's position (ui/interface/recording/). */
  onRecording: ((m: Extract<FromCore, { type: 'record-state' | 'record-data' }>) => void) | null = null;
  onReplay: ((m: Extract<FromCore, { type: 'replay-state' }>) => void) | null = null;
  /** A replay is on screen instead of a robot. */
  replaying = false;

  constructor(private readonly events: SessionEvents) {
    this.core = this.spawnCore();
  }

  /**
   * `maps`: a restored session's maps, imported by the new Core before its first frame. `robot`: the
   * battery's starting charge (mAh) and the Home Base (floor frame) the emulator starts with.
   */
  async connectEmulator(
    plan: FloorPlan,
    settings: CoreSettings,
    seed: number,
    noise: boolean,
    maps: SavedMaps | null = null,
    robot: { initial_charge_mah?: number; dock?: Pose | null } = {},
  ): Promise<void> {
    this.resetView(plan, maps);
    this.replaying = false;
    this.emulatorBase = robot.dock ?? null;
    this.kind = 'emulator';
    this.emulator?.terminate();
    const emu = new Worker(new URL('../../runtime/emulator-worker.ts', import.meta.url), { type: 'module', name: 'emss-emulator' });
    this.emulator = emu;
    emu.onmessage = (ev: MessageEvent<FromEmulator>) => {
      const m = ev.data;
      if (m.type === 'truth') {
        this.truth = m.pose;
        this.emulatorState = m.state;
        this.emulatorBase = m.home_base;
      } else if (m.type === 'home-base') {
        this.emulatorBase = m.pose;
        const done = this.baseWaiters.get(m.id);
        this.baseWaiters.delete(m.id);
        done?.({ ok: m.ok, ...(m.error ? { error: m.error } : {}) });
      } else this.events.link('error', 'failed', m.message);
    };
    const ch = new MessageChannel();
    const rgba = plan.rgba.slice();
    const start: ToEmulator = {
      type: 'start',
      rgba,
      width_px: plan.width_px,
      height_px: plan.height_px,
      mm_per_px: plan.mm_per_px,
      start: plan.start,
      seed,
      noise,
      ...(robot.initial_charge_mah !== undefined ? { initial_charge_mah: robot.initial_charge_mah } : {}),
      dock: robot.dock ?? null,
      model: settings.model ?? 'create',
      port: ch.port1,
    };
    emu.postMessage(start, [ch.port1, rgba.buffer]);
    const core: CoreSettings = { ...settings, exactEncoders: !noise };
    this.toCore({ type: 'connect', connection: ++this.connection, transport: { kind: 'emulator', port: ch.port2 }, settings: core, startPose: plan.start, ...withMaps(maps) }, [ch.port2]);
  }

  /** Record on (from the next Connect, or from now while connected) or off (the file is finished). */
  record(on: boolean, map: { name: string } | null): void {
    this.toCore({ type: 'record', on, map });
  }

  /** A camera still into the recording in progress. */
  recordCamera(jpeg: Uint8Array): void {
    this.toCore({ type: 'record-camera', jpeg });
  }

  /** Replays a recording (its bytes are handed to the core worker) on `plan`, if the map is known. */
  replay(bytes: Uint8Array, plan: FloorPlan | null): void {
    this.resetView(plan, null);
    this.stopEmulator();
    this.kind = null;
    this.replaying = true;
    this.toCore({ type: 'replay-open', connection: ++this.connection, bytes }, [bytes.buffer as ArrayBuffer]);
  }

  replayControl(c: { playing?: boolean; speed?: ReplaySpeed; seek_ms?: number }): void {
    this.toCore({ type: 'replay-control', ...c });
  }

  connectSerial(info: PortInfo | null, settings: CoreSettings, startPose: Pose, maps: SavedMaps | null = null): void {
    this.resetView(null, maps);
    this.replaying = false;
    this.stopEmulator();
    this.kind = 'serial';
    this.serialInfo = info;
    this.serialBaud = robotModel(settings.model).baud;
    this.toCore({ type: 'connect', connection: ++this.connection, transport: { kind: 'serial', info, baud: robotModel(settings.model).baud }, settings, startPose, ...withMaps(maps) });
  }

  /**
   * Fetches the Core's maps blob into `maps` when the maps changed since the last one (the page's heat
   * and robot-map versions tell). No live Core, or no answer within `MAPS_REPLY_MS`: `maps` stays.
   */
  async refreshMaps(): Promise<void> {
    if (this.link !== 'connected' && this.link !== 'connecting') return;
    const heat_version = this.heat.version;
    const exploration_version = this.exploration.version;
    if (heat_version === 0 && exploration_version === 0) return; // no frame yet
    if (this.maps && this.maps.heat_version === heat_version && this.maps.exploration_version === exploration_version) return;
    const blob = await new Promise<Uint8Array | null>((resolve) => {
      const done = (b: Uint8Array | null): void => {
        clearTimeout(timer);
        this.mapsWaiters = this.mapsWaiters.filter((w) => w !== done);
        resolve(b);
      };
      const timer = setTimeout(() => done(null), MAPS_REPLY_MS);
      this.mapsWaiters.push(done);
      this.toCore({ type: 'export-maps' });
    });
    if (blob) this.maps = { blob, heat_version, exploration_version };
  }

  disconnect(): void {
    this.replaying = false;
    this.toCore({ type: 'disconnect', connection: this.connection });
    this.stopEmulator();
  }

  /** Whether an emulator is running (its Home Base can be placed). */
  get emulating(): boolean {
    return this.emulator !== null;
  }

  /**
   * Puts the emulator's Home Base down, moves it or (null) takes it away; resolves with the emulator's
   * answer (its message when the spot is refused). No emulator running: refused at once.
   */
  placeEmulatorBase(pose: Pose | null): Promise<{ ok: boolean; error?: string }> {
    const emu = this.emulator;
    if (!emu) return Promise.resolve({ ok: false, error: 'The emulator is not running.' });
    const id = this.nextBaseId++;
    return new Promise((resolve) => {
      const timer = setTimeout(() => {
        this.baseWaiters.delete(id);
        resolve({ ok: false, error: 'The emulator did not answer within 2 s; the Home Base may not have moved.' });
      }, 2000);
      this.baseWaiters.set(id, (r) => {
        clearTimeout(timer);
        resolve(r);
      });
      emu.postMessage({ type: 'home-base', id, pose } satisfies ToEmulator);
    });
  }

  /** The emulator's cable pulled (the disconnect path, for tests and demos). */
  unplugEmulator(): void {
    this.emulator?.postMessage({ type: 'unplug' } satisfies ToEmulator);
  }

  /** The emulated robot stops talking for `ms` but stays connected (tests the watchdog path). */
  muteEmulator(ms: number): void {
    this.emulator?.postMessage({ type: 'mute', ms } satisfies ToEmulator);
  }

  /** Test hook: post any message to the core worker (e2e tests inject a hang to test the backstop). */
  sendRaw(m: unknown): void {
    this.core.postMessage(m);
  }

  send(m: ToCore): void {
    this.toCore(m);
  }

  /** Once per displayed frame: ask the worker for the next frame unless one is still on its way. */
  pump(nowMs: number): void {
    if (this.link !== 'connected' && this.link !== 'connecting') return;
    if (this.lastAliveMs > 0) {
      const silent = nowMs - this.lastAliveMs;
      this.pageFramesSinceAlive += 1;
      if (silent > WORKER_HANG_MS && this.pageFramesSinceAlive >= HANG_MIN_PAGE_FRAMES) {
        this.lastAliveMs = 0;
        this.events.stalled(silent);
        void this.recoverStalledCore(`The core stopped responding (no heartbeat from its worker for ${Math.round(silent)} ms).`);
        return;
      }
    }
    if (this.waitingSince) {
      this.framesWaited += 1;
      // Blame the worker only if the page itself kept running meanwhile: when the whole machine is
      // starved, the page's frames slow down too, and the core's own 200 ms watchdog still guards the robot.
      if (nowMs - this.waitingSince > WORKER_STALL_MS && this.framesWaited >= STALL_MIN_PAGE_FRAMES) {
        this.events.stalled(nowMs - this.waitingSince);
        void this.recoverStalledCore(`The core stopped responding for over ${WORKER_STALL_MS / 1000} s.`);
      }
      return;
    }
    this.waitingSince = nowMs;
    this.framesWaited = 0;
    this.toCore({ type: 'frame', heat_version: this.heat.version, exploration_version: this.exploration.version });
  }

  /**
   * The core worker stopped answering (a hang in the core, or the worker died): the robot would keep its
   * last command, so the page stops it itself — through the emulator directly, or by opening the serial
   * port here once the worker is gone — and starts a fresh core worker for the next Connect.
   */
  private async recoverStalledCore(what: string): Promise<void> {
    this.core.terminate();
    this.waitingSince = 0;
    this.link = 'error';
    if (this.kind === 'emulator') this.emulator?.postMessage({ type: 'halt' } satisfies ToEmulator);
    let stopped = this.kind === 'emulator';
    if (this.kind === 'serial') {
      try {
        const port = await findGrantedPort(navigator, this.serialInfo);
        await port.open({ ...CREATE_SERIAL_OPTIONS, baudRate: this.serialBaud }); // the chosen model's baud
        const w = port.writable!.getWriter();
        await w.write(STOP_BYTES);
        w.releaseLock();
        await port.close();
        stopped = true;
      } catch {
        stopped = false;
      }
    }
    this.stopEmulator();
    this.core = this.spawnCore();
    this.events.link(
      'error',
      'failed',
      `${what} ` +
        (stopped ? 'The robot was sent a stop from the page.' : 'The page could not send the stop: switch the robot off.') +
        ' Click Connect to start again.',
    );
  }

  private spawnCore(): Worker {
    this.lastAliveMs = 0; // a new worker is judged from its first heartbeat on
    const w = new Worker(new URL('../../runtime/core-worker.ts', import.meta.url), { type: 'module', name: 'emss-core' });
    w.onmessage = (ev: MessageEvent<FromCore>) => this.onCore(ev.data);
    // The worker stops the robot itself for whatever fails inside it (runtime/core-loop.ts); an error that
    // reaches the page means the worker could not, so the page stops the robot as for a hung worker.
    w.onerror = (ev) => {
      ev.preventDefault();
      const what = `The core worker failed: ${ev.message || 'unknown error'}.`;
      if (w !== this.core) return;
      if (this.link === 'connected' || this.link === 'connecting') void this.recoverStalledCore(what);
      else this.events.link('error', 'failed', what);
    };
    return w;
  }

  /** The Task and Settings editors' commands to the core worker. */
  sendEditor(m: ToCoreEditor): void {
    this.core.postMessage(m);
  }

  private onCore(m: FromCore): void {
    if (isEditorReply(m)) return void this.onEditorReply?.(m);
    if (m.type === 'alive') {
      this.lastAliveMs = performance.now();
      this.pageFramesSinceAlive = 0;
      return;
    }
    if (m.type === 'maps') {
      // Replies come in request order; the oldest waiter takes this one.
      this.mapsWaiters[0]?.(m.blob);
      return;
    }
    if (m.type === 'notice') {
      this.events.notice(m.level, m.message);
      return;
    }
    if (m.type === 'record-state' || m.type === 'record-data') return void this.onRecording?.(m);
    if (m.type === 'replay-state') return void this.onReplay?.(m);
    if (m.type === 'replay-restarted') {
      // A seek back re-runs the recording on a new Core: its maps and path start over.
      this.snapshot = null;
      this.path.length = 0;
      this.heat.clear();
      this.exploration.clear();
      this.explorationKnownCells = 0;
      return;
    }
    if (m.type === 'link') {
      if (m.connection !== undefined && m.connection !== this.connection) return; // of a connect since replaced
      this.link = m.state;
      this.waitingSince = 0;
      if (m.state !== 'connected' && m.state !== 'connecting') this.stopEmulator();
      this.events.link(m.state, m.kind, m.message);
      return;
    }
    this.waitingSince = 0;
    if (m.heat) this.heat.apply(m.heat);
    if (m.exploration && m.exploration.version < this.exploration.version) {
      // The core started its map over (a new cell size): drop ours; the next frame asks for all of it.
      this.exploration.clear();
    } else if (m.exploration) {
      this.exploration.apply(m.exploration);
      this.explorationKnownCells = m.exploration.known_cells;
    }
    if (m.snapshot) {
      this.snapshot = m.snapshot;
      this.extendPath(m.snapshot.pose);
    }
    this.stats = m.stats;
    this.events.frame(m.snapshot, m.serial, m.stats);
  }

  private extendPath(p: Pose): void {
    const last = this.path[this.path.length - 1];
    if (last && Math.hypot(p.x_mm - last[0], p.y_mm - last[1]) < PATH_STEP_MM) return;
    this.path.push([p.x_mm, p.y_mm]);
    if (this.path.length > PATH_MAX_POINTS) this.path.splice(0, this.path.length - PATH_MAX_POINTS);
  }

  private resetView(plan: FloorPlan | null, maps: SavedMaps | null): void {
    this.plan = plan;
    this.emulatorBase = null;
    this.maps = maps;
    this.snapshot = null;
    this.truth = null;
    this.path.length = 0;
    this.heat.clear();
    this.exploration.clear();
    this.explorationKnownCells = 0;
  }

  private stopEmulator(): void {
    if (!this.emulator) return;
    this.emulator.postMessage({ type: 'stop' } satisfies ToEmulator);
    const e = this.emulator;
    this.emulator = null;
    setTimeout(() => e.terminate(), 100);
  }

  private toCore(m: ToCore, transfer: Transferable[] = []): void {
    this.core.postMessage(m, transfer);
  }
}

/** The connect message's maps: copied (not transferred), the page keeps the blob to save until the Core has newer maps. */
function withMaps(maps: SavedMaps | null): { maps?: Uint8Array } {
  return maps ? { maps: maps.blob } : {};
}
