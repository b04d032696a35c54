// The Interface's Record button and replay controls. Record before Connect records the session from
// the Core's start (replays exactly); while connected it records from that moment. A recording opened
// here (or `#/replay?file=…`) replays in place of a robot: play/pause, 1× / 10× / as fast as possible,
// and a slider that seeks (back means re-running from the start, which "max" speed makes quick).
import { btn, h, labelled, select } from '../../dom';
import type { FromCore, LinkState, ReplaySpeed } from '../../../runtime/messages';
import { onReplayRequest } from '../../../app/replay-request';
import { downloadSink, pickFileSink, recordingFileName, type RecordingSink } from './sink';

/** Largest recording the page opens (it is read into memory for the replay). */
export const MAX_REPLAY_BYTES = 512 * 1024 * 1024;

/** What the panel needs of the page's Session (ui/interface/session.ts), `P` its floor plan. */
export interface RecordingSession<P> {
  onRecording: ((m: Extract<FromCore, { type: 'record-state' | 'record-data' }>) => void) | null;
  onReplay: ((m: Extract<FromCore, { type: 'replay-state' }>) => void) | null;
  readonly replaying: boolean;
  plan: P | null;
  record(on: boolean, map: { name: string } | null): void;
  replay(bytes: Uint8Array, plan: P | null): void;
  replayControl(c: { playing?: boolean; speed?: ReplaySpeed; seek_ms?: number }): void;
}

export interface RecordingPanelHost<P> {
  session: RecordingSession<P>;
  /** The bundled floor plan of that name, for the replay's Physical layer; null if there is none. */
  plan(name: string): Promise<P | null>;
  /** The bundled map the next emulator Connect uses, or null (a Create, an own PNG). */
  mapName(): string | null;
  log(level: 'info' | 'warning' | 'error', message: string): void;
}

type RecordState = Extract<FromCore, { type: 'record-state' }>['state'];

export class RecordingPanel<P> {
  readonly root: HTMLElement;
  private readonly recordBtn = btn('● Record', () => void this.toggleRecord(), { id: 'record' });
  private readonly openBtn = btn('Open recording…', () => this.fileInput.click(), { id: 'replay-open' });
  private readonly fileInput = h('input', { type: 'file', accept: '.mcap', id: 'replay-file', hidden: '', 'aria-label': 'Recording to replay' });
  private readonly recordStatus = h('div', { class: 'status', id: 'record-status' }, '');
  private readonly playBtn = btn('Pause', () => this.togglePlay(), { id: 'replay-play' });
  private readonly speedSel = Object.assign(select([['1', '1×'], ['10', '10×'], ['max', 'As fast as possible']], 'Replay speed'), { id: 'replay-speed' });
  private readonly slider = h('input', { type: 'range', id: 'replay-seek', min: '0', max: '0', step: '100', value: '0', 'aria-label': 'Replay position' });
  private readonly timeText = h('span', { id: 'replay-time' }, '');
  private readonly controls: HTMLElement;
  private state: RecordState = 'off';
  private sink: RecordingSink | null = null;
  /** Why the recording in progress stopped, when it failed (kept beside "saved"). */
  private failure: string | null = null;
  private playing = false;
  private dragging = false;
  private link: LinkState = 'idle';
  private planAsked: string | null = null;
  /** A replay was asked for (`#/replay?file=…`): the page does not auto-connect the emulator. */
  replayWanted = false;

  constructor(private readonly host: RecordingPanelHost<P>) {
    this.controls = h('div', { id: 'replay-controls', hidden: '' },
      h('div', { class: 'row' }, this.playBtn, this.slider, this.timeText),
    );
    this.root = h('fieldset', { id: 'recording' }, h('legend', {}, 'Recording'),
      h('div', { class: 'row' }, this.recordBtn, this.openBtn, this.fileInput),
      h('div', { class: 'row' }, labelled('Replay speed ', this.speedSel)),
      this.recordStatus,
      this.controls,
    );
    host.session.onRecording = (m) => (m.type === 'record-state' ? this.onState(m) : this.onData(m));
    host.session.onReplay = (m) => this.onReplayState(m);
    this.fileInput.addEventListener('change', () => void this.openFile());
    this.speedSel.addEventListener('change', () => host.session.replayControl({ speed: speedOf(this.speedSel.value) }));
    this.slider.addEventListener('input', () => (this.dragging = true));
    this.slider.addEventListener('change', () => {
      this.dragging = false;
      host.session.replayControl({ seek_ms: Number(this.slider.value) });
    });
    onReplayRequest((file) => {
      this.replayWanted = true;
      void this.openBundled(file);
    });
  }

  /** Whether a recording is being written now (the camera's stills go into it). */
  get writing(): boolean {
    return this.state === 'on';
  }

  /** The page's link state changed (Connect, Disconnect, a replay starting or ending). */
  linkChanged(state: LinkState): void {
    this.link = state;
    const live = (state === 'connected' || state === 'connecting') && !this.host.session.replaying;
    this.openBtn.disabled = live;
    this.recordBtn.disabled = this.host.session.replaying;
    this.controls.hidden = !this.host.session.replaying || !(state === 'connected' || state === 'connecting');
  }

  /** Just before Connect: an armed recording learns which map the session runs on. */
  beforeConnect(): void {
    if (this.state === 'armed') this.host.session.record(true, this.mapRef());
  }

  private mapRef(): { name: string } | null {
    const name = this.host.mapName();
    return name ? { name } : null;
  }

  private async toggleRecord(): Promise<void> {
    if (this.state !== 'off') {
      this.recordBtn.disabled = true;
      this.host.session.record(false, null);
      return;
    }
    const name = recordingFileName();
    this.sink = (await pickFileSink(name)) ?? downloadSink(name, document);
    this.host.session.record(true, this.mapRef());
  }

  private onState(m: Extract<FromCore, { type: 'record-state' }>): void {
    this.state = m.state;
    this.recordBtn.disabled = this.host.session.replaying;
    this.recordBtn.textContent = m.state === 'off' ? '● Record' : '■ Stop recording';
    this.recordBtn.dataset.state = m.state;
    const where = this.sink?.kind === 'file' ? 'streamed to the chosen file' : 'downloaded at Stop';
    const text: Record<Exclude<RecordState, 'off'>, string> = {
      armed: `Recording starts with the next Connect (${where}).`,
      on: `Recording: ${mb(m.bytes)} so far (${where}).`,
    };
    // 'off' keeps the last word (where the recording went), unless something failed.
    if (m.state !== 'off') this.failure = null;
    if (m.error) this.failure = m.error;
    if (m.error) this.recordStatus.textContent = m.error;
    else if (m.state !== 'off') this.recordStatus.textContent = text[m.state];
    if (m.error) this.host.log('error', m.error);
  }

  private onData(m: Extract<FromCore, { type: 'record-data' }>): void {
    const sink = this.sink;
    if (!sink) return;
    if (m.bytes.length) sink.write(m.bytes);
    if (!m.done) return;
    this.sink = null;
    if (!sink.bytes && sink.kind === 'download') return; // a recording that failed before its first byte
    void sink.close().then(
      () => {
        const saved = `Recording saved: ${mb(sink.bytes)} (MCAP, opens in Foxglove and replays here).`;
        const text = this.failure ? `${this.failure} ${saved}` : saved;
        this.recordStatus.textContent = text;
        this.host.log('info', text);
      },
      (e: unknown) => this.host.log('error', `The recording could not be saved: ${String((e as Error).message ?? e)}`),
    );
  }

  private async openFile(): Promise<void> {
    const f = this.fileInput.files?.[0];
    this.fileInput.value = '';
    if (!f) return;
    if (f.size > MAX_REPLAY_BYTES) {
      this.host.log('error', `${f.name} is ${mb(f.size)}; the replay opens recordings up to ${mb(MAX_REPLAY_BYTES)}.`);
      return;
    }
    await this.replay(new Uint8Array(await f.arrayBuffer()), f.name);
  }

  private async openBundled(file: string): Promise<void> {
    const r = await fetch(`${import.meta.env?.BASE_URL ?? '/'}recordings/${file}`);
    if (!r.ok) {
      this.host.log('error', `The recording recordings/${file} could not be loaded (HTTP ${r.status}).`);
      return;
    }
    await this.replay(new Uint8Array(await r.arrayBuffer()), file);
  }

  private async replay(bytes: Uint8Array, name: string): Promise<void> {
    if ((this.link === 'connected' || this.link === 'connecting') && !this.host.session.replaying) {
      this.host.log('warning', 'Disconnect first: a replay takes the place of the robot.');
      return;
    }
    this.host.log('info', `Replaying ${name}.`);
    this.playing = true;
    this.planAsked = null;
    this.host.session.replay(bytes, null);
    this.host.session.replayControl({ speed: speedOf(this.speedSel.value) });
  }

  private togglePlay(): void {
    this.host.session.replayControl({ playing: !this.playing });
  }

  private onReplayState(m: Extract<FromCore, { type: 'replay-state' }>): void {
    if (m.map && this.planAsked !== m.map.name) {
      // The floor plan the recording ran on, under the replayed robot (the Physical layer).
      const name = (this.planAsked = m.map.name);
      void this.host.plan(name).then((p) => {
        if (!p) this.planAsked = null; // the bundled maps may not be listed yet: asked again next time
        else if (this.host.session.replaying && this.planAsked === name) this.host.session.plan = p;
      });
    }
    this.playing = m.playing;
    this.playBtn.textContent = m.playing ? 'Pause' : m.done ? 'Ended' : 'Play';
    this.playBtn.disabled = m.done && !m.playing;
    this.controls.dataset.done = String(m.done);
    this.slider.max = String(Math.ceil(m.duration_ms));
    if (!this.dragging) this.slider.value = String(Math.round(m.position_ms));
    this.timeText.textContent = ` ${clock(m.position_ms)} / ${clock(m.duration_ms)}`;
  }
}

function speedOf(v: string): ReplaySpeed {
  return v === 'max' ? 'max' : v === '10' ? 10 : 1;
}

function mb(bytes: number): string {
  return bytes < 1024 * 1024 ? `${(bytes / 1024).toFixed(1)} KB` : `${(bytes / 1024 / 1024).toFixed(2)} MB`;
}

function clock(ms: number): string {
  const s = Math.floor(ms / 1000);
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, '0')}`;
}
