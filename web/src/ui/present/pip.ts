// The robot's camera as a picture in the picture of the Present view: on while the Interface's Camera
// panel is on, from the same device at the same resolution (its stored choice, followed through the
// `storage` event). A MediaStream cannot cross tabs, so this tab opens the camera itself; the browser
// has the permission from the Interface's tab of the same site.
import { CAMERA_PREFS_KEY, cameraErrorText, constraintsOf, loadCameraPrefs } from '../interface/camera/camera-model';
import { hIn } from '../dom';

export class PresentCamera {
  private readonly video: HTMLVideoElement;
  private stream: MediaStream | null = null;
  private error: string | null = null;
  private active = false;
  private want = '';
  private readonly onStorage = (e: StorageEvent): void => {
    if (e.key === CAMERA_PREFS_KEY) void this.sync();
  };

  constructor(private readonly doc: Document, into: HTMLElement) {
    this.video = hIn(doc, 'video', { class: 'present-pip', id: 'present-pip', autoplay: '', muted: '', playsinline: '', hidden: '' });
    this.video.muted = true;
    into.append(this.video);
  }

  start(): void {
    this.active = true;
    this.doc.defaultView?.addEventListener('storage', this.onStorage);
    void this.sync();
  }

  stop(): void {
    this.active = false;
    this.doc.defaultView?.removeEventListener('storage', this.onStorage);
    this.close();
    this.want = '';
  }

  state(): { on: boolean; width: number; height: number; error: string | null } {
    return { on: this.stream !== null && !this.video.hidden, width: this.video.videoWidth, height: this.video.videoHeight, error: this.error };
  }

  private async sync(): Promise<void> {
    const prefs = loadCameraPrefs(this.doc.defaultView?.localStorage ?? null);
    const key = prefs.on ? JSON.stringify(constraintsOf(prefs)) : '';
    if (key === this.want) return;
    this.want = key;
    this.close();
    if (!prefs.on || !this.active) return;
    try {
      const stream = await this.doc.defaultView!.navigator.mediaDevices.getUserMedia(constraintsOf(prefs));
      if (this.want !== key || !this.active) {
        for (const t of stream.getTracks()) t.stop();
        return;
      }
      this.stream = stream;
      this.error = null;
      this.video.srcObject = stream;
      this.video.hidden = false;
      await this.video.play().catch(() => undefined);
    } catch (e) {
      this.error = cameraErrorText(e); // the Interface's panel says it to the user; the watcher sees no corner
    }
  }

  private close(): void {
    for (const t of this.stream?.getTracks() ?? []) t.stop();
    this.stream = null;
    this.video.srcObject = null;
    this.video.hidden = true;
  }
}
