// The recording worker's work, free of worker globals (runtime/recording-worker.ts is its shell; tests
// run it on a MessageChannel): it takes the core worker's journal batches in order, turns them into
// the MCAP file (SessionRecorder: JSON, chunks, zstd), hands the file back in pieces as chunks
// complete, and gives each batch's buffer back for reuse. A failure is reported once, with the file
// ended properly when the writer itself is still sound, else with the pieces it had.
import type { CoreSnapshot } from '../core/types';
import { readBatch, type BatchMessage } from './batch';
import { FORMAT_VERSION, toBase64, type StartRecord } from './format';
import { SessionRecorder } from './writer';

export type ToWriter =
  | {
      type: 'start';
      nowMs: number;
      /** performance.timeOrigin of the core worker, whose clock the event times are. */
      originMs: number;
      config: Record<string, unknown>;
      /** Mid-session: the Core's `settings_json()`, which becomes `config.settings`. */
      settingsJson: string | null;
      /** The Core's maps blob at the start, if any. */
      maps: Uint8Array | null;
      midSession: boolean;
      map: { name: string } | null;
    }
  | BatchMessage
  /** Stop: the batches before it are the last; the file ends. */
  | { type: 'finish' }
  /** Tests only (the shells pass `faults`): `throw` fails the next batch, `hang` stops answering. */
  | { type: 'fault'; kind: 'throw' | 'hang'; message: string };

export type FromWriter =
  /** The file's next piece, in order; `total` bytes so far. */
  | { type: 'data'; bytes: Uint8Array; total: number }
  /** Batch `seq` is read: its buffer for a later batch. */
  | { type: 'ack'; seq: number; buffer: ArrayBuffer }
  /** The file's last piece. */
  | { type: 'done'; bytes: Uint8Array; total: number }
  /** The recording failed: `bytes` the last piece there is; `complete`: the file was still ended properly. */
  | { type: 'failed'; message: string; bytes: Uint8Array; total: number; complete: boolean };

type Post = (m: FromWriter, transfer?: Transferable[]) => void;

export class RecordingWriterHost {
  private rec: SessionRecorder | null = null;
  private chain: Promise<void> = Promise.resolve();
  private over = false;
  private total = 0;
  private faultNext: string | null = null;
  private hung = false;
  /** The task of the last task list the journal sent, repeated in the snapshots until the next. */
  private task: unknown = null;

  constructor(
    private readonly post: Post,
    /** Whether `fault` messages are honoured (development builds and tests). */
    private readonly faults = false,
  ) {}

  receive(m: ToWriter): void {
    if (this.hung) return;
    if (m.type === 'fault') {
      if (!this.faults) return;
      if (m.kind === 'hang') this.hung = true;
      else this.faultNext = m.message;
      return;
    }
    // One message at a time, in order: the writer awaits inside.
    this.chain = this.chain.then(() => this.handle(m)).catch((e: unknown) => this.fail(e));
  }

  private async handle(m: Exclude<ToWriter, { type: 'fault' }>): Promise<void> {
    if (this.over || this.hung) return;
    if (m.type === 'start') {
      const config = m.settingsJson === null ? m.config : { ...m.config, settings: JSON.parse(m.settingsJson) as unknown };
      const start: StartRecord = { format: FORMAT_VERSION, source: 'emss-web', config, maps: m.maps ? toBase64(m.maps) : '', mid_session: m.midSession, map: m.map };
      this.rec = await SessionRecorder.create(start, m.nowMs, m.originMs);
      return;
    }
    const rec = this.rec;
    if (!rec) throw new Error(`a "${m.type}" message came before the recording started`);
    if (m.type === 'finish') {
      const tail = await rec.finish();
      this.over = true;
      this.total += tail.length;
      this.post({ type: 'done', bytes: tail, total: this.total }, [tail.buffer as ArrayBuffer]);
      return;
    }
    if (this.faultNext !== null) throw new Error(this.faultNext);
    this.write(rec, m);
    this.post({ type: 'ack', seq: m.seq, buffer: m.buffer }, [m.buffer]);
    const piece = await rec.take();
    if (rec.error) throw new Error(`the MCAP writer failed: ${rec.error}`);
    if (piece.length) {
      this.total += piece.length;
      this.post({ type: 'data', bytes: piece, total: this.total }, [piece.buffer as ArrayBuffer]);
    }
  }

  /** A batch's events into the recorder (its byte events copied: the buffer goes back). */
  private write(rec: SessionRecorder, m: BatchMessage): void {
    for (const e of readBatch(m)) {
      switch (e.kind) {
        case 'rx':
          rec.rx(e.nowMs, e.bytes);
          break;
        case 'tx':
          rec.tx(e.nowMs, e.bytes);
          break;
        case 'tick':
          rec.tick(e.nowMs, e.wallMs);
          break;
        case 'input':
          rec.input(e.nowMs, e.op, e.args);
          break;
        case 'snapshot': {
          const s = JSON.parse(e.snapshot.json) as CoreSnapshot;
          if (e.snapshot.tasks !== null) this.task = currentTask(e.snapshot.tasks);
          rec.snapshot(e.nowMs, s, e.snapshot.due, this.task);
          break;
        }
        case 'settings':
          rec.settings(e.nowMs, JSON.parse(e.json));
          break;
        case 'explorationMap':
          rec.explorationMap(e.nowMs, e.bytes);
          break;
        case 'finalMaps':
          rec.finalMaps(e.nowMs, e.bytes);
          break;
        case 'camera':
          rec.cameraImage(e.nowMs, e.bytes);
          break;
      }
    }
  }

  private async fail(e: unknown): Promise<void> {
    if (this.over) return;
    this.over = true;
    const message = e instanceof Error ? e.message : String(e);
    let bytes: Uint8Array = new Uint8Array(0);
    let complete = false;
    const rec = this.rec;
    if (rec) {
      // A sound writer (the failure was in what it was fed) still ends the file: summary, footer.
      try {
        if (!rec.error) {
          bytes = await rec.finish();
          complete = true;
        } else bytes = await rec.take();
      } catch {
        bytes = await rec.take().catch(() => new Uint8Array(0));
      }
    }
    this.total += bytes.length;
    this.post({ type: 'failed', message, bytes, total: this.total, complete }, [bytes.buffer as ArrayBuffer]);
  }
}

/** The running task (or the last in the list) with its phase, for the snapshot channel. */
function currentTask(tasksJson: string): unknown {
  try {
    const list = JSON.parse(tasksJson) as { state?: string }[];
    return list.find((t) => t.state === 'Running') ?? list[list.length - 1] ?? null;
  } catch {
    return null;
  }
}
