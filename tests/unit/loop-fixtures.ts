// Doubles for the core worker loop's tests (interface-core-loop.test.ts, runtime-faults.test.ts): a
// scripted Core that parses OI stream frames like the real one (counting valid and bad frames) and
// keeps a 2000-entry log ring like it, and a clock the test steps by hand.
import type { CoreLike } from '../../web/src/core/robot';
import type { CoreSnapshot } from '../../web/src/core/types';

type LogEntry = CoreSnapshot['log'][number];
export const CORE_LOG_CAPACITY = 2000;

/** A scripted core: echoes what it was fed, answers each tick with a Drive Direct of its joystick. */
export class ScriptedCore implements CoreLike {
  fed: number[] = [];
  ticks: number[] = [];
  joy = [0, 0];
  estop = false;
  throwOnTick = false;
  /** What the next `tick` throws instead of answering (a WebAssembly trap, say). */
  throwError: unknown = null;
  panicMessage: string | null = null;
  disconnects = 0;
  motionStops = 0;
  startups = 0;
  frames = 0;
  badFrames = 0;
  private pending: number[] = [];
  private ring: LogEntry[] = [];
  private seq = 0;
  private snapshotSeq = 0;

  startupBytes = (): Uint8Array => {
    this.startups += 1;
    return Uint8Array.of(128, 131, 148, 2, 19, 20);
  };
  /** The arrival time the loop gave with each chunk (a recording's journal stamps the bytes with it). */
  arrivals: (number | undefined)[] = [];
  onSerialBytes = (b: Uint8Array, atMs?: number): void => {
    this.arrivals.push(atMs);
    this.fed.push(...b);
    this.pending.push(...b);
    this.parse();
  };
  tick = (now: number): Uint8Array => {
    if (this.throwError) throw this.throwError;
    if (this.throwOnTick) throw new Error('unreachable executed');
    this.ticks.push(now);
    const v = this.estop ? 0 : Math.round(this.joy[1]! * 200);
    return Uint8Array.of(145, (v >> 8) & 0xff, v & 0xff, (v >> 8) & 0xff, v & 0xff);
  };
  setJoystick = (x: number, y: number): void => void (this.joy = [x, y]);
  emergencyStop = (): void => void (this.estop = true);
  releaseEmergencyStop = (): void => void (this.estop = false);
  blockMove = (): void => undefined;
  blockTurn = (): void => undefined;
  disconnected = (): void => void (this.disconnects += 1);
  stopMotion = (): void => {
    this.motionStops += 1;
    this.joy = [0, 0];
  };
  takePanicMessage = (): string | null => {
    const m = this.panicMessage;
    this.panicMessage = null;
    return m;
  };
  /** Writes a log entry into the ring (the oldest goes beyond CORE_LOG_CAPACITY), as the Core does. */
  logLine(message: string): void {
    this.seq += 1;
    this.ring.push({ seq: this.seq, time_ms: 0, wall_ms: null, level: 'info', source: 'test', message });
    if (this.ring.length > CORE_LOG_CAPACITY) this.ring.shift();
  }
  snapshot = (): CoreSnapshot => {
    const log = this.ring.filter((e) => e.seq > this.snapshotSeq);
    this.snapshotSeq = this.seq;
    return {
      time_ms: 0,
      pose: { x_mm: 0, y_mm: 0, heading_deg: 0 },
      wheels: { left_mm_s: 0, right_mm_s: 0 },
      controller: 'emss',
      tracker: 'arc',
      mode: 'Idle',
      emergency_stop: this.estop,
      emergency_stop_reason: null,
      watchdog: { tripped: false, reason: null, timeout_ms: 200, frame_age_ms: null },
      connected: true,
      full_mode: false,
      sensors: {},
      ir_range_mm: null,
      frames: this.frames,
      bad_frames: this.badFrames,
      distance_total_mm: 0,
      block: null,
      joystick: [0, 0],
      task_running: false,
      heat_version: 0,
      exploration_version: 0,
      exploration_known_cells: 0,
      log,
    } as CoreSnapshot;
  };
  heatTilesSince = (v: number) => ({ version: v, cell_mm: 10, tile_cells: 64, tiles: [] });
  free = (): void => undefined;

  /** OI stream frames: 19, n, n bytes, checksum (all bytes sum to 0 mod 256); anything else is skipped. */
  private parse(): void {
    const b = this.pending;
    let i = 0;
    while (i < b.length) {
      if (b[i] !== 19) {
        i += 1;
        continue;
      }
      if (i + 1 >= b.length) break;
      const n = b[i + 1]!;
      if (i + n + 3 > b.length) break;
      const sum = b.slice(i, i + n + 3).reduce((a, x) => a + x, 0) & 0xff;
      if (sum === 0) {
        this.frames += 1;
        i += n + 3;
      } else {
        this.badFrames += 1;
        i += 1;
      }
    }
    this.pending = b.slice(i);
  }
}

export { ManualClock } from '../support/manual-clock';
