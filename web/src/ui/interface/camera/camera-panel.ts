// The Camera panel: the laptop's or a USB camera's picture beside the viewport (getUserMedia), a choice
// of device and resolution kept across reloads, a clear message when permission is refused or there is
// no camera, and snapshots saved as PNG stamped with the robot's pose (file name, caption, tEXt chunk).
// The Present view opens the same camera from the same stored choice (present/pip.ts).
import type { Pose } from '../../../core/types';
import { btn, h, labelled, select } from '../../dom';
import {
  CAMERA_PREFS_KEY,
  POSE_KEYWORD,
  RESOLUTIONS,
  cameraErrorText,
  constraintsOf,
  loadCameraPrefs,
  saveCameraPrefs,
  snapshotCaption,
  snapshotFileName,
  withTextChunk,
  type CameraPrefs,
  type ResolutionId,
} from './camera-model';

export interface CameraPanelEnv {
  /** The robot's tracked pose now, or null before the first frame. */
  pose(): Pose | null;
  log(level: 'info' | 'warning' | 'error', message: string): void;
}

export class CameraPanel {
  readonly root: HTMLFieldSetElement;
  /** Goes beside the viewports; hidden while the camera is off. */
  readonly picture: HTMLElement;
  private readonly video = h('video', { id: 'camera-video', autoplay: '', muted: '', playsinline: '', 'aria-label': 'The robot\'s camera' });
  private readonly deviceSel = Object.assign(select([['', 'Default camera']], 'Camera device'), { id: 'camera-device' });
  private readonly resolutionSel = Object.assign(select(RESOLUTIONS.map((r) => [r.id, r.label]), 'Camera resolution'), { id: 'camera-resolution' });
  private readonly startBtn = btn('Start camera', () => void this.start(), { id: 'camera-start' });
  private readonly stopBtn = btn('Stop camera', () => this.stop(), { id: 'camera-stop' });
  private readonly snapBtn = btn('Snapshot', () => void this.snapshot(), { id: 'camera-snapshot', title: 'Save the picture as a PNG stamped with the robot\'s pose' });
  private readonly statusEl = h('div', { class: 'status', id: 'camera-status', role: 'status' }, 'Camera off.');
  private stream: MediaStream | null = null;
  private prefs: CameraPrefs;

  constructor(private readonly env: CameraPanelEnv) {
    this.prefs = loadCameraPrefs(safeStorage());
    this.resolutionSel.value = this.prefs.resolution;
    this.video.muted = true;
    this.picture = h('div', { class: 'camera-picture', id: 'camera-picture', hidden: '' }, this.video);
    this.root = h('fieldset', { id: 'camera-panel' }, h('legend', {}, 'Camera'),
      h('div', { class: 'row' }, labelled('Device ', this.deviceSel)),
      h('div', { class: 'row' }, labelled('Resolution ', this.resolutionSel)),
      h('div', { class: 'row' }, this.startBtn, this.stopBtn, this.snapBtn),
      this.statusEl,
    );
    const restart = (): void => {
      this.prefs = { ...this.prefs, deviceId: this.deviceSel.value, resolution: this.resolutionSel.value as ResolutionId };
      saveCameraPrefs(safeStorage(), this.prefs);
      if (this.stream) void this.start();
    };
    this.deviceSel.addEventListener('change', restart);
    this.resolutionSel.addEventListener('change', restart);
    this.setRunning(false);
    void this.listDevices();
    // On when the page was left with it on (the permission, once given, is remembered by the browser).
    if (this.prefs.on) void this.start();
  }

  get running(): boolean {
    return this.stream !== null;
  }

  async start(): Promise<void> {
    this.stopTracks();
    const md = navigator.mediaDevices;
    if (!md?.getUserMedia) return this.failed({ name: 'NoMediaDevices' });
    this.setStatus('Starting the camera…', false);
    let stream: MediaStream;
    try {
      stream = await md.getUserMedia(constraintsOf(this.prefs));
    } catch (e) {
      return this.failed(e);
    }
    this.stream = stream;
    this.video.srcObject = stream;
    await this.video.play().catch(() => undefined);
    this.picture.hidden = false;
    this.setRunning(true);
    this.prefs = { ...this.prefs, on: true };
    saveCameraPrefs(safeStorage(), this.prefs);
    await this.listDevices(); // names are only given once the permission is
    const track = stream.getVideoTracks()[0];
    const s = track?.getSettings() ?? {};
    this.setStatus(`${track?.label || 'Camera'}: ${s.width ?? '?'}×${s.height ?? '?'} px${s.frameRate ? ` at ${Math.round(s.frameRate)} fps` : ''}.`, false);
    track?.addEventListener('ended', () => {
      if (this.stream !== stream) return;
      this.stopTracks();
      this.setStatus('The camera went away (unplugged or taken by another program). Press Start camera again.', true);
    });
  }

  stop(): void {
    this.stopTracks();
    this.prefs = { ...this.prefs, on: false };
    saveCameraPrefs(safeStorage(), this.prefs);
    this.setStatus('Camera off.', false);
  }

  /** One still of the picture now as a PNG with the pose in a tEXt chunk; null while the camera is off.
   * (The hook a recording can take frames from.) */
  async grab(): Promise<{ png: Uint8Array; pose: Pose | null; wall_ms: number } | null> {
    if (!this.stream || !this.video.videoWidth) return null;
    const pose = this.env.pose();
    const now = new Date();
    const w = this.video.videoWidth;
    const hgt = this.video.videoHeight;
    const band = Math.max(18, Math.round(hgt / 16));
    const canvas = Object.assign(h('canvas'), { width: w, height: hgt + band });
    const ctx = canvas.getContext('2d')!;
    ctx.drawImage(this.video, 0, 0, w, hgt);
    ctx.fillStyle = '#000';
    ctx.fillRect(0, hgt, w, band);
    ctx.fillStyle = '#fff';
    ctx.font = `${Math.round(band * 0.7)}px ui-monospace, monospace`;
    ctx.textBaseline = 'middle';
    ctx.fillText(snapshotCaption(pose, now), 6, hgt + band / 2, w - 12);
    const blob = await new Promise<Blob | null>((resolve) => canvas.toBlob(resolve, 'image/png'));
    if (!blob) return null;
    const meta = JSON.stringify({ ...(pose ?? {}), wall_ms: now.getTime() });
    return { png: withTextChunk(new Uint8Array(await blob.arrayBuffer()), POSE_KEYWORD, meta), pose, wall_ms: now.getTime() };
  }

  /** The picture now as a JPEG at most `max_px` wide (for recordings: a few kB); null while off. */
  async grabJpeg(max_px = 640, quality = 0.7): Promise<Uint8Array | null> {
    if (!this.stream || !this.video.videoWidth) return null;
    const scale = Math.min(1, max_px / this.video.videoWidth);
    const w = Math.max(1, Math.round(this.video.videoWidth * scale));
    const hgt = Math.max(1, Math.round(this.video.videoHeight * scale));
    const canvas = Object.assign(h('canvas'), { width: w, height: hgt });
    canvas.getContext('2d')!.drawImage(this.video, 0, 0, w, hgt);
    const blob = await new Promise<Blob | null>((resolve) => canvas.toBlob(resolve, 'image/jpeg', quality));
    return blob ? new Uint8Array(await blob.arrayBuffer()) : null;
  }

  async snapshot(): Promise<void> {
    const still = await this.grab();
    if (!still) return this.setStatus('Start the camera first: there is no picture to save.', true);
    const name = snapshotFileName(still.pose, new Date(still.wall_ms));
    const url = URL.createObjectURL(new Blob([still.png.slice()], { type: 'image/png' }));
    const a = h('a', { href: url, download: name });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
    this.env.log('info', `Camera snapshot saved as ${name}.`);
  }

  private failed(e: unknown): void {
    this.stopTracks();
    const msg = cameraErrorText(e);
    this.setStatus(msg, true);
    this.env.log('warning', msg);
  }

  private stopTracks(): void {
    for (const t of this.stream?.getTracks() ?? []) t.stop();
    this.stream = null;
    this.video.srcObject = null;
    this.picture.hidden = true;
    this.setRunning(false);
  }

  private setRunning(on: boolean): void {
    this.startBtn.disabled = on;
    this.stopBtn.disabled = !on;
    this.snapBtn.disabled = !on;
  }

  private setStatus(text: string, error: boolean): void {
    this.statusEl.textContent = text;
    this.statusEl.dataset.error = String(error);
  }

  private async listDevices(): Promise<void> {
    const md = navigator.mediaDevices;
    if (!md?.enumerateDevices) return;
    const cams = (await md.enumerateDevices().catch(() => [] as MediaDeviceInfo[])).filter((d) => d.kind === 'videoinput' && d.deviceId);
    const keep = this.prefs.deviceId;
    this.deviceSel.replaceChildren(new Option('Default camera', ''));
    cams.forEach((d, i) => this.deviceSel.add(new Option(d.label || `Camera ${i + 1}`, d.deviceId)));
    this.deviceSel.value = cams.some((d) => d.deviceId === keep) ? keep : '';
  }
}

/** localStorage, or null where the browser refuses it. */
function safeStorage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

export { CAMERA_PREFS_KEY };
