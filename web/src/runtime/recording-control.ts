// The core worker's recorder: armed before a Connect it records the session from the Core's start
// (an exact replay); switched on mid-session it starts from the Core's pose, settings and maps of that
// moment. On the Core's thread it only keeps the journal (recording/batch.ts: events appended to a
// preallocated batch, full batches transferred); the file is written by the recording worker
// (runtime/recording-worker.ts, recording/writer-host.ts), whose pieces pass through here to the page
// (`record-data`) as chunks complete. A recording worker that fails (throws, dies, stops answering)
// ends the recording with an error naming what failed and the pieces it had; the Core never waits for
// it and goes on.
import type { JournalingCore, RecordingHub } from '../recording/journal';
import { EventJournal, type BatchMessage } from '../recording/batch';
import type { FromWriter, ToWriter } from '../recording/writer-host';
import type { FromCore } from './messages';

/** The recording worker as the core worker sees it (a Worker, or a MessageChannel in tests). */
export interface WriterLink {
  post(m: ToWriter, transfer?: Transferable[]): void;
  onMessage: ((m: FromWriter) => void) | null;
  /** The worker died of an error that escaped it. */
  onError: ((message: string) => void) | null;
  terminate(): void;
}

/** The status line ("Recording: 1.2 MB so far") is refreshed this often, and the batch in hand is handed
 * over once it is this old, so a quiet robot's events still reach the file within ten seconds or so. */
const TIMER_MS = 1000;
export const HAND_OVER_AFTER_MS = 10_000;
/** A batch the recording worker has not read after this long means it is dead or hopelessly behind. */
export const WRITER_TIMEOUT_MS = 15_000;

interface Session {
  link: WriterLink;
  journal: EventJournal;
  /** seq → when handed over, for the batches the writer has not read yet. */
  unread: Map<number, number>;
  total: number;
  /** The size the page was last told (the status is posted only when it grew: a message costs the thread). */
  shownTotal: number;
  ending: boolean;
  /** When Stop handed the last batch over (the writer must end the file within the timeout). */
  endingAtMs: number;
  over: boolean;
  stopTimer: () => void;
  /** Resolves when the file is complete or the recording failed. */
  settled: Promise<void>;
  settle: () => void;
}

/** `Worker` wrapped as a `WriterLink`; an error inside it is handled here, never reported as the core
 * worker's own (its global `error` handler would take it for the Core failing). */
export function workerLink(w: Worker): WriterLink {
  const link: WriterLink = {
    post: (m, transfer) => w.postMessage(m, transfer ?? []),
    onMessage: null,
    onError: null,
    terminate: () => w.terminate(),
  };
  w.addEventListener('message', (ev: MessageEvent<FromWriter>) => link.onMessage?.(ev.data));
  w.addEventListener('error', (ev) => {
    ev.preventDefault();
    link.onError?.(ev.message || 'an error escaped it');
  });
  w.addEventListener('messageerror', () => link.onError?.('a message from it could not be read'));
  return link;
}

export class WorkerRecording {
  readonly hub: RecordingHub = { journal: null, now: () => performance.now(), failed: (e) => this.journalFailed(e) };
  private armed = false;
  private map: { name: string } | null = null;
  private session: Session | null = null;

  constructor(
    private readonly post: (m: FromCore, transfer?: Transferable[]) => void,
    private readonly every: (ms: number, fn: () => void) => () => void,
    /** Starts a recording worker (one per recording). */
    private readonly startWriter: () => WriterLink,
    /** How long a batch may wait unread (and Stop for the file's end) before the writer is given up,
     * ms of `every`'s clock (a bench that runs faster than real time gives it more). */
    private readonly writerTimeoutMs = WRITER_TIMEOUT_MS,
  ) {}

  get recording(): boolean {
    return this.hub.journal !== null;
  }

  /** Until the last recording's file is complete (or it failed). */
  settled(): Promise<void> {
    return this.session?.settled ?? Promise.resolve();
  }

  /** The page's Record / Stop. `live`: the running Core and the JSON it was created with. */
  async set(on: boolean, map: { name: string } | null | undefined, live: { core: JournalingCore; config: Record<string, unknown> } | null): Promise<void> {
    if (map !== undefined) this.map = map;
    if (!on) {
      this.armed = false;
      if (this.hub.journal) this.finish(live?.core ?? null);
      else if (!this.session || this.session.over) this.state('off');
      return;
    }
    if (this.hub.journal || (this.session && !this.session.over)) return;
    if (!live) {
      this.armed = true;
      this.state('armed');
      return;
    }
    const pose = live.core.lastSnapshot?.pose ?? live.config.start_pose ?? null;
    let maps: Uint8Array;
    try {
      maps = live.core.exportMaps();
    } catch (e) {
      this.state('off', `The recording could not start: ${String((e as Error).message ?? e)}`);
      return;
    }
    this.begin({ ...live.config, start_pose: pose }, maps, true, live.core);
  }

  /** A Core was just created (before its first byte): an armed recording starts here. */
  async connected(core: JournalingCore, config: Record<string, unknown>, maps: Uint8Array | undefined): Promise<void> {
    if (!this.armed || this.hub.journal) return;
    this.armed = false;
    this.begin(config, maps ? maps.slice() : null, false, core);
  }

  /** The Core is about to go (Disconnect, a new Connect): the recording ends with its last state. */
  async ending(core: JournalingCore | null): Promise<void> {
    if (this.hub.journal) this.finish(core);
  }

  /** A camera still (JPEG) for the recording in progress; dropped when none runs. */
  camera(jpeg: Uint8Array): void {
    const j = this.hub.journal;
    if (!j) return;
    try {
      j.camera(this.hub.now(), jpeg);
    } catch (e) {
      this.journalFailed(e);
    }
  }

  /** Tests: a fault in the running recording's worker (`throw` fails its next batch — an error that
   * escapes the worker when the message starts with "uncaught:" —, `hang` makes it stop answering). */
  testFault(kind: 'throw' | 'hang', message: string): void {
    const s = this.session;
    if (s && !s.over) s.link.post({ type: 'fault', kind, message });
  }

  private begin(config: Record<string, unknown>, maps: Uint8Array | null, midSession: boolean, core: JournalingCore): void {
    const now = this.hub.now();
    let link: WriterLink;
    let settings: string;
    try {
      settings = core.inner.wasm.settings_json();
      link = this.startWriter();
    } catch (e) {
      this.state('off', `The recording could not start: the recording worker did not start (${String((e as Error).message ?? e)}).`);
      return;
    }
    let settle = (): void => undefined;
    const settled = new Promise<void>((r) => (settle = r));
    const s: Session = {
      link,
      journal: new EventJournal((m, transfer) => this.handOver(s, m, transfer)),
      unread: new Map(),
      total: 0,
      shownTotal: 0,
      ending: false,
      endingAtMs: 0,
      over: false,
      stopTimer: () => undefined,
      settled,
      settle,
    };
    link.onMessage = (m) => this.fromWriter(s, m);
    link.onError = (message) => this.failed(s, `the recording worker failed: ${message}`);
    // Mid-session the settings in force are the start's too (a fresh Core gets them before the replay).
    const start: ToWriter = { type: 'start', nowMs: now, originMs: performance.timeOrigin, config, settingsJson: midSession ? settings : null, maps, midSession, map: this.map };
    link.post(start, maps ? [maps.buffer as ArrayBuffer] : []);
    s.journal.settings(now, settings);
    this.session = s;
    core.journalStarted(now);
    this.hub.journal = s.journal;
    s.stopTimer = this.every(TIMER_MS, () => this.onTimer(s));
    this.state('on');
  }

  private handOver(s: Session, m: BatchMessage, transfer: ArrayBuffer[]): void {
    s.unread.set(m.seq, this.hub.now());
    s.link.post(m, transfer);
  }

  private onTimer(s: Session): void {
    if (s.over) return;
    const now = this.hub.now();
    const j = s.journal;
    if (!s.ending && j.pending && now - j.oldestMs >= HAND_OVER_AFTER_MS) j.flush();
    for (const sentMs of s.unread.values()) {
      if (now - sentMs >= this.writerTimeoutMs) {
        this.failed(s, `the recording worker stopped answering: ${s.unread.size} batch(es) of the journal unread for ${Math.round((now - sentMs) / 1000)} s (it may have run out of memory)`);
        return;
      }
      break; // the oldest is first
    }
    if (s.ending && now - s.endingAtMs >= this.writerTimeoutMs) {
      this.failed(s, `the recording worker did not end the file within ${this.writerTimeoutMs / 1000} s of Stop`);
      return;
    }
    if (!s.ending && s.total !== s.shownTotal) {
      s.shownTotal = s.total;
      this.state('on', undefined, s.total);
    }
  }

  private fromWriter(s: Session, m: FromWriter): void {
    if (s.over) return;
    switch (m.type) {
      case 'ack':
        s.unread.delete(m.seq);
        s.journal.recycle(m.buffer);
        return;
      case 'data':
        s.total = m.total;
        this.post({ type: 'record-data', bytes: m.bytes, done: false }, [m.bytes.buffer as ArrayBuffer]);
        return;
      case 'done':
        s.total = m.total;
        this.end(s);
        s.link.terminate(); // one worker per recording: its work is done
        this.post({ type: 'record-data', bytes: m.bytes, done: true }, [m.bytes.buffer as ArrayBuffer]);
        this.state('off');
        return;
      case 'failed':
        this.failed(s, `the recording worker failed: ${m.message}`, m);
        return;
    }
  }

  /** The journal itself threw on the Core's thread: the recording ends, the Core's call goes on. */
  private journalFailed(e: unknown): void {
    const s = this.session;
    if (s && !s.over) this.failed(s, `the journal in the core worker failed: ${String((e as Error).message ?? e)}`);
  }

  /** Stop: the Core's last state into the journal, every batch to the writer, then the file's end. */
  private finish(core: JournalingCore | null): void {
    const s = this.session;
    if (!s || s.over || s.ending) return;
    const j = s.journal;
    const now = this.hub.now();
    try {
      if (core) {
        const last = core.lastSnapshot;
        if (last) j.snapshot(now, { json: JSON.stringify({ ...last, log: [] }), due: true, tasks: null });
        j.settings(now, core.inner.wasm.settings_json());
        j.finalMaps(now, core.exportMaps());
      }
    } catch {
      // a Core that trapped has no maps to give; the file still ends properly
    }
    s.ending = true;
    s.endingAtMs = now;
    this.hub.journal = null;
    try {
      j.flush();
      s.link.post({ type: 'finish' });
    } catch (e) {
      this.failed(s, `the journal could not be handed to the recording worker: ${String((e as Error).message ?? e)}`);
    }
  }

  /** The recording failed: it ends (the Core goes on unrecorded) and the page gets what there is. */
  private failed(s: Session, what: string, last?: Extract<FromWriter, { type: 'failed' }>): void {
    if (s.over) return;
    if (last) s.total = last.total;
    this.end(s);
    try {
      s.link.terminate();
    } catch {
      // already gone
    }
    const bytes = last?.bytes ?? new Uint8Array(0);
    const kept =
      s.total === 0
        ? 'Nothing of it could be saved.'
        : last?.complete
          ? `The ${kb(s.total)} recorded up to the failure were saved as a complete file.`
          : `The ${kb(s.total)} written before the failure were saved; the file has no index and lacks the last seconds before the failure (this app still replays it).`;
    // The error first, so the page saves the file with it in view.
    this.state('off', `The recording stopped: ${what}. The robot and the Core were not affected; the session goes on unrecorded. ${kept}`);
    this.post({ type: 'record-data', bytes, done: true }, [bytes.buffer as ArrayBuffer]);
  }

  private end(s: Session): void {
    s.over = true;
    s.stopTimer();
    if (this.hub.journal === s.journal) this.hub.journal = null;
    s.settle();
  }

  private state(state: 'off' | 'armed' | 'on', error?: string, bytes = 0): void {
    this.post({ type: 'record-state', state, bytes, ...(error ? { error } : {}) });
  }
}

function kb(bytes: number): string {
  return bytes < 1024 * 1024 ? `${(bytes / 1024).toFixed(1)} KB` : `${(bytes / 1024 / 1024).toFixed(2)} MB`;
}
