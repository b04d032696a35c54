// The core worker's recorder: armed before a Connect it records the session from the Core's start
// (an exact replay); switched on mid-session it starts from the Core's pose, settings and maps of that
// moment. The file leaves the worker in pieces as it grows (`record-data`), so neither the worker nor
// the page holds it whole unless the page has nowhere to stream it (see ui/interface/recording/).
import { JournalingCore, type RecordingHub } from '../recording/journal';
import { FORMAT_VERSION, toBase64, type StartRecord } from '../recording/format';
import { SessionRecorder } from '../recording/writer';
import type { FromCore } from './messages';

/** Pieces are posted to the page at least this often while recording. */
const FLUSH_EVERY_MS = 1000;

export class WorkerRecording {
  readonly hub: RecordingHub = { recorder: null, now: () => performance.now() };
  private armed = false;
  private map: { name: string } | null = null;
  private stopFlush: (() => void) | null = null;

  constructor(
    private readonly post: (m: FromCore, transfer?: Transferable[]) => void,
    private readonly every: (ms: number, fn: () => void) => () => void,
  ) {}

  get recording(): boolean {
    return this.hub.recorder !== null;
  }

  /** The page's Record / Stop. `live`: the running Core and the JSON it was created with. */
  async set(on: boolean, map: { name: string } | null | undefined, live: { core: JournalingCore; config: Record<string, unknown> } | null): Promise<void> {
    if (map !== undefined) this.map = map;
    if (!on) {
      this.armed = false;
      if (this.hub.recorder) await this.finish(live?.core ?? null);
      else this.state('off');
      return;
    }
    if (this.hub.recorder) return;
    if (!live) {
      this.armed = true;
      this.state('armed');
      return;
    }
    const pose = live.core.lastSnapshot?.pose ?? live.config.start_pose ?? null;
    let settings: unknown = {};
    let maps = '';
    try {
      settings = JSON.parse(live.core.inner.wasm.settings_json());
      maps = toBase64(live.core.exportMaps());
    } catch (e) {
      this.state('off', `The recording could not start: ${String((e as Error).message ?? e)}`);
      return;
    }
    await this.begin({ ...live.config, start_pose: pose, settings }, maps, true, live.core);
  }

  /** A Core was just created (before its first byte): an armed recording starts here. */
  async connected(core: JournalingCore, config: Record<string, unknown>, maps: Uint8Array | undefined): Promise<void> {
    if (!this.armed || this.hub.recorder) return;
    this.armed = false;
    await this.begin(config, maps ? toBase64(maps) : '', false, core);
  }

  /** The Core is about to go (Disconnect, a new Connect): the recording ends with its last state. */
  async ending(core: JournalingCore | null): Promise<void> {
    if (this.hub.recorder) await this.finish(core);
  }

  private async begin(config: Record<string, unknown>, maps: string, midSession: boolean, core: JournalingCore): Promise<void> {
    const now = this.hub.now();
    const start: StartRecord = { format: FORMAT_VERSION, source: 'emss-web', config, maps, mid_session: midSession, map: this.map };
    let rec: SessionRecorder;
    try {
      rec = await SessionRecorder.create(start, now, performance.timeOrigin);
      rec.settings(now, JSON.parse(core.inner.wasm.settings_json()));
    } catch (e) {
      this.state('off', `The recording could not start: ${String((e as Error).message ?? e)}`);
      return;
    }
    this.hub.recorder = rec;
    this.stopFlush = this.every(FLUSH_EVERY_MS, () => void this.flush(false));
    this.state('on');
  }

  private async flush(done: boolean, last?: Uint8Array): Promise<void> {
    const rec = this.hub.recorder;
    const bytes = last ?? (rec ? await rec.take() : new Uint8Array(0));
    if (bytes.length || done) this.post({ type: 'record-data', bytes, done }, [bytes.buffer as ArrayBuffer]);
    if (rec && !done) this.state('on');
  }

  private async finish(core: JournalingCore | null): Promise<void> {
    const rec = this.hub.recorder!;
    this.stopFlush?.();
    this.stopFlush = null;
    const now = this.hub.now();
    try {
      if (core) {
        const last = core.lastSnapshot;
        if (last) rec.snapshot(now, { ...last, log: [] }, () => null, true);
        rec.settings(now, JSON.parse(core.inner.wasm.settings_json()));
        rec.finalMaps(now, core.exportMaps());
      }
    } catch {
      // a Core that trapped has no maps to give; the file still ends properly
    }
    this.hub.recorder = null;
    try {
      const head = await rec.take();
      if (head.length) this.post({ type: 'record-data', bytes: head, done: false }, [head.buffer as ArrayBuffer]);
      const tail = await rec.finish();
      this.post({ type: 'record-data', bytes: tail, done: true }, [tail.buffer as ArrayBuffer]);
      this.state('off');
    } catch (e) {
      this.post({ type: 'record-data', bytes: new Uint8Array(0), done: true });
      this.state('off', String((e as Error).message ?? e));
    }
  }

  private state(state: 'off' | 'armed' | 'on', error?: string): void {
    this.post({ type: 'record-state', state, bytes: this.hub.recorder?.bytesWritten ?? 0, ...(error ? { error } : {}) });
  }
}
