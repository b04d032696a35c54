// A live session as the core worker runs it, in Node: the real WASM Core in the worker loop (CoreLoop)
// against the real WASM Emulator over a MessageChannel, with the recorder's taps and a hand-driven
// clock (15 ms steps, the loop's timers fired in order, the page's frame every 150 ms). The recording
// worker is `writer` (in this thread by default). Used by the recording tests and the recording bench.
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, emulatorFrom, type EmulatorLike } from '../../web/src/core/robot';
import type { PortMessage, Pose } from '../../web/src/core/types';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import { MessagePortTransport } from '../../web/src/transport/emulator';
import type { FromCore } from '../../web/src/runtime/messages';
import { JournalingCore, TappedTransport } from '../../web/src/recording/journal';
import { WorkerRecording, type WriterLink } from '../../web/src/runtime/recording-control';
import { inThreadWriter } from './in-thread-writer';
import { squareRoomRgba } from './rooms';
import { ManualClock } from './manual-clock';

export const MM_PER_PX = 20;
export const SIZE_PX = 200; // a 4 m × 4 m room with a pillar
export const START: Pose = { x_mm: 1000, y_mm: 2000, heading_deg: 0 };

export interface SessionOptions {
  seed: number;
  noise: boolean;
  exactEncoders: boolean;
  /** Starts the recording worker; the in-thread host by default. */
  writer?: () => WriterLink;
  /** The recorder's writer timeout, ms of the session's clock (the bench runs ~15× real time). */
  writerTimeoutMs?: number;
  /** Wraps the Core's calls (the bench times them). */
  instrument?: (core: ReturnType<typeof coreFrom>) => void;
  /** Called between steps, before the timers (the joystick's resend). */
  beforeStep?: (t: number) => void;
}

export class RecordedSession {
  readonly clock = new ManualClock();
  readonly pieces: Uint8Array[] = [];
  readonly posted: FromCore[] = [];
  done = false;
  readonly recording: WorkerRecording;
  readonly emu: EmulatorLike;
  readonly core: JournalingCore;
  readonly loop: CoreLoop;
  readonly config: Record<string, unknown>;
  readonly writers: WriterLink[] = [];
  private heatVersion = 0;
  private explorationVersion = 0;

  constructor(wasm: Wasm, private readonly o: SessionOptions) {
    const clock = this.clock;
    const startWriter = o.writer ?? inThreadWriter;
    this.recording = new WorkerRecording(
      (m) => {
        this.posted.push(m);
        if (m.type === 'record-data') {
          this.pieces.push(m.bytes);
          this.done ||= m.done;
        }
      },
      clock.every,
      () => {
        const w = startWriter();
        this.writers.push(w);
        return w;
      },
      o.writerTimeoutMs,
    );
    this.recording.hub.now = clock.now;
    this.emu = emulatorFrom(wasm, { rgba: squareRoomRgba(SIZE_PX, 5, (r, c) => r > 80 && r < 110 && c > 120 && c < 150), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: o.seed, noise: o.noise });
    const ch = new MessageChannel();
    ch.port1.onmessage = (ev: MessageEvent<PortMessage>) => {
      if (ev.data.type === 'bytes') this.emu.write(ev.data.bytes);
    };
    this.config = { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: o.exactEncoders, start_pose: START };
    const inner = coreFrom(wasm, this.config, START);
    o.instrument?.(inner);
    this.core = new JournalingCore(inner, this.recording.hub);
    this.loop = new CoreLoop(this.core, new TappedTransport(new MessagePortTransport(ch.port2), this.recording.hub), clock, (m) => this.posted.push(m));
    this.port = ch.port1;
  }

  private readonly port: MessagePort;

  get t(): number {
    return this.clock.t;
  }

  /** One 15 ms step: the emulator's bytes in, the loop's turn, due timers, the page's frame. */
  async step(d: number): Promise<void> {
    this.clock.t += 15;
    this.o.beforeStep?.(this.t);
    const out = this.emu.advance(15);
    if (out.length) this.port.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage);
    await new Promise((r) => setImmediate(r));
    await new Promise((r) => setImmediate(r));
    // The loop's timers fire after its turn, in the order they were set (CoreLoop's Node tests' way).
    for (const timer of this.clock.timers) {
      while (timer.on && timer.next <= this.t) {
        timer.next += timer.every;
        timer.fn();
      }
    }
    if (d % 150 === 0) {
      // The page's frame: the tiles changed since the versions it holds, as Session asks.
      const f = this.loop.frame(this.heatVersion, this.explorationVersion);
      this.heatVersion = f.heat?.version ?? this.heatVersion;
      this.explorationVersion = f.exploration?.version ?? this.explorationVersion;
    }
  }

  async run(ms: number): Promise<void> {
    for (let d = 0; d < ms; d += 15) await this.step(d);
  }

  /** The pieces handed to the page so far, as one file. */
  file(): Uint8Array {
    const out = new Uint8Array(this.pieces.reduce((n, p) => n + p.length, 0));
    this.pieces.reduce((at, p) => (out.set(p, at), at + p.length), 0);
    return out;
  }

  /** The recorder's states posted to the page, in order (with their errors). */
  states(): Extract<FromCore, { type: 'record-state' }>[] {
    return this.posted.filter((m): m is Extract<FromCore, { type: 'record-state' }> => m.type === 'record-state');
  }
}
