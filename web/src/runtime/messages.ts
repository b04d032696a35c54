// Messages between the page, the core worker and the emulator worker. Bytes travel as transferred
// ArrayBuffers; snapshots are pulled by the page once per displayed frame so nothing queues up.
import type { CoreSettings, CoreSnapshot, EmulatorParams, ExplorationTiles, HeatTiles, Pose } from '../core/types';
import type { PortInfo } from '../transport/webserial';
import type { TransportErrorKind } from '../transport/transport';


export type LinkState = 'idle' | 'connecting' | 'connected' | 'disconnected' | 'error';

export type TransportChoice = { kind: 'serial'; info: PortInfo | null; baud?: number } | { kind: 'emulator'; port: MessagePort };

export type ToCore =
  /**
   * `maps`: a saved session's map blob (`RobotCore.exportMaps`), imported before the first frame.
   * `connection`: the page's number for this connect; the link states of it carry it back.
   */
  | { type: 'connect'; connection: number; transport: TransportChoice; settings: CoreSettings; startPose: Pose | null; maps?: Uint8Array }
  /** Asks for the Core's maps blob; answered by `{ type: 'maps' }`. */
  | { type: 'export-maps' }
  /** Ends connection `connection` (its `idle` carries the number back). */
  | { type: 'disconnect'; connection: number }
  | { type: 'joystick'; x: number; y: number }
  | { type: 'estop' }
  | { type: 'release-estop' }
  | { type: 'block-move'; distance_mm: number; speed_mm_s: number }
  | { type: 'block-turn'; angle_deg: number; speed_deg_s: number }
  | { type: 'frame'; heat_version: number; exploration_version?: number }
  /** The floor plan the views fed by the core worker draw (runtime/view-feed.ts); null: none. */
  | { type: 'view-map'; map: ViewMap | null }
  /** Recording (web/src/recording/): on before Connect records from the start; on while connected, from now. */
  | { type: 'record'; on: boolean; map?: { name: string } | null }
  /** A camera still for the recording in progress (JPEG; dropped when none runs). */
  | { type: 'record-camera'; jpeg: Uint8Array }
  /** Replays an MCAP recording instead of a robot (runtime/replay-loop.ts). */
  | { type: 'replay-open'; connection: number; bytes: Uint8Array }
  | { type: 'replay-control'; playing?: boolean; speed?: ReplaySpeed; seek_ms?: number };

/** The floor plan the Interface's emulator runs on, so a view in another tab can draw the Physical layer
 * (the view feed, runtime/view-feed.ts). */
export type ViewMap =
  | { kind: 'bundled'; name: string; file: string; mm_per_px: number }
  | { kind: 'own'; name: string; mm_per_px: number; png: Uint8Array };

/** 1×, 10× the recorded pace, or as fast as the machine goes. */
export type ReplaySpeed = 1 | 10 | 'max';

export interface SerialTraffic {
  /** Bytes since the previous frame, capped (the hex view shows the tail). */
  rx: Uint8Array;
  tx: Uint8Array;
  rx_total: number;
  tx_total: number;
}

export interface TickStats {
  ticks: number;
  /** Wall time of recent `tick` calls into the WASM core, ms. */
  recent_ms: number[];
  /** Wall time of handling each chunk of robot bytes: parse (on_serial_bytes) + tick + queueing the write. */
  recent_frame_ms: number[];
}

export type FromCore =
  /**
   * `connection`: the connect, replay or disconnect this state belongs to. The page ignores the states
   * of one it has since replaced: a superseded loop's late "idle" must not stop the new emulator.
   */
  | { type: 'link'; state: LinkState; kind?: TransportErrorKind; message?: string; connection?: number }
  /** The answer to `export-maps`: the blob, or null with no live Core (nothing to replace the saved one). */
  | { type: 'maps'; blob: Uint8Array | null }
  | { type: 'notice'; level: 'info' | 'warning' | 'error'; message: string }
  /** The recording's state; `bytes` written so far. */
  | { type: 'record-state'; state: 'off' | 'armed' | 'on'; bytes: number; error?: string }
  /** The next piece of the recording's file, in order; `done` with the last. */
  | { type: 'record-data'; bytes: Uint8Array; done: boolean }
  /** `map`: the bundled floor plan the recording ran on, if it names one. */
  | { type: 'replay-state'; position_ms: number; duration_ms: number; playing: boolean; speed: ReplaySpeed; done: boolean; map: { name: string } | null }
  /** The replayed Core was created anew (a seek back): the page drops its maps and path. */
  | { type: 'replay-restarted' }
  /** The worker's heartbeat, every HEARTBEAT_MS from its own timer: a hung worker sends none. */
  | { type: 'alive' }
  | {
      type: 'frame';
      snapshot: CoreSnapshot | null;
      heat: HeatTiles | null;
      /** The robot's exploration map, tiles changed since the page's `exploration_version` (absent without one). */
      exploration?: ExplorationTiles | null;
      serial: SerialTraffic;
      stats: TickStats;
    };

export type ToEmulator =
  | ({ type: 'start'; port: MessagePort } & EmulatorParams)
  | { type: 'stop' }
  | { type: 'unplug' }
  /** The page's last resort when the core worker hangs: the emulated robot gets a stop directly. */
  | { type: 'halt' }
  /** The robot goes silent for a while but stays connected (a glitching cable): the watchdog's case. */
  | { type: 'mute'; ms: number }
  /** Puts the Home Base down, moves it, or (null) takes it away; answered by `home-base` with the same id. */
  | { type: 'home-base'; id: number; pose: Pose | null };

export type FromEmulator =
  /** The ground truth every 50 ms, with the Home Base where the emulator has it (floor frame). */
  | { type: 'truth'; pose: Pose; state: Record<string, unknown>; home_base: Pose | null }
  | { type: 'home-base'; id: number; ok: boolean; error?: string; pose: Pose | null }
  | { type: 'error'; message: string };

/** How often the core worker says it is alive; the page declares it hung after WORKER_HANG_MS without. */
export const HEARTBEAT_MS = 50;
