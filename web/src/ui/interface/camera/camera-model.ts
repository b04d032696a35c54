// The robot's camera (the report's robot carried a VGA camera) without the DOM: the user's choice of
// device and resolution as kept across reloads, the getUserMedia constraints, what each failure means
// in words, and the snapshot's stamp — its file name, its caption and the pose written into the PNG.
import type { Pose } from '../../../core/types';

/** localStorage key of the camera choice; the Present view reads it too (and its `storage` events). */
export const CAMERA_PREFS_KEY = 'emss.camera.v1';

export const RESOLUTIONS = [
  { id: '320x240', width: 320, height: 240, label: '320×240 (QVGA)' },
  { id: '640x480', width: 640, height: 480, label: '640×480 (VGA, the report\'s camera)' },
  { id: '1280x720', width: 1280, height: 720, label: '1280×720 (HD)' },
] as const;
export type ResolutionId = (typeof RESOLUTIONS)[number]['id'];

export interface CameraPrefs {
  /** The camera is on: the Interface shows it and the Present view puts it in its corner. */
  on: boolean;
  /** A `MediaDeviceInfo.deviceId`, or '' for the browser's default camera. */
  deviceId: string;
  resolution: ResolutionId;
}

export const DEFAULT_CAMERA_PREFS: CameraPrefs = { on: false, deviceId: '', resolution: '640x480' };

/** Whatever was stored, made valid: unknown fields dropped, a bad value replaced by its default. */
export function parseCameraPrefs(text: string | null): CameraPrefs {
  let raw: unknown = null;
  try {
    raw = text ? JSON.parse(text) : null;
  } catch {
    raw = null;
  }
  const r = (typeof raw === 'object' && raw !== null ? raw : {}) as Partial<Record<keyof CameraPrefs, unknown>>;
  return {
    on: r.on === true,
    deviceId: typeof r.deviceId === 'string' ? r.deviceId : '',
    resolution: RESOLUTIONS.some((x) => x.id === r.resolution) ? (r.resolution as ResolutionId) : DEFAULT_CAMERA_PREFS.resolution,
  };
}

export function loadCameraPrefs(storage: Pick<Storage, 'getItem'> | null): CameraPrefs {
  try {
    return parseCameraPrefs(storage?.getItem(CAMERA_PREFS_KEY) ?? null);
  } catch {
    return { ...DEFAULT_CAMERA_PREFS };
  }
}

export function saveCameraPrefs(storage: Pick<Storage, 'setItem'> | null, prefs: CameraPrefs): void {
  try {
    storage?.setItem(CAMERA_PREFS_KEY, JSON.stringify(prefs));
  } catch {
    // storage disabled: the choice holds for this page
  }
}

/** The getUserMedia request: the chosen device exactly (when one is chosen) at the chosen size, ideally. */
export function constraintsOf(p: CameraPrefs): MediaStreamConstraints {
  const r = RESOLUTIONS.find((x) => x.id === p.resolution) ?? RESOLUTIONS[1];
  return {
    audio: false,
    video: { ...(p.deviceId ? { deviceId: { exact: p.deviceId } } : {}), width: { ideal: r.width }, height: { ideal: r.height } },
  };
}

/** What a getUserMedia failure means for the user, and what to do. */
export function cameraErrorText(e: unknown): string {
  const name = typeof e === 'object' && e !== null && 'name' in e ? String((e as { name: unknown }).name) : '';
  switch (name) {
    case 'NotAllowedError':
    case 'SecurityError':
      return 'Camera permission was refused. Allow the camera for this site (the camera icon in the address bar, or the site settings) and press Start camera again.';
    case 'NotFoundError':
    case 'OverconstrainedError':
      return 'No camera was found. Plug in a USB camera (or open the laptop\'s lid) and press Start camera again.';
    case 'NotReadableError':
    case 'AbortError':
      return 'The camera is in use by another program or could not be started. Close the other program and press Start camera again.';
    case 'NoMediaDevices':
      return 'This browser gives no camera access here: it needs a secure origin (https, or http://127.0.0.1) and a browser with getUserMedia.';
    default:
      return `The camera could not be started: ${e instanceof Error ? e.message : String(e)}.`;
  }
}

/** "20261216-213005": the snapshot's time in the file name (local time, sortable). */
export function stampTime(d: Date): string {
  const p = (n: number): string => String(n).padStart(2, '0');
  return `${d.getFullYear()}${p(d.getMonth() + 1)}${p(d.getDate())}-${p(d.getHours())}${p(d.getMinutes())}${p(d.getSeconds())}`;
}

/** `emss-snapshot-20261216-213005-x2425mm-y2375mm-h90deg.png`; `-nopose` before the robot's first frame. */
export function snapshotFileName(pose: Pose | null, d: Date): string {
  const where = pose ? `x${Math.round(pose.x_mm)}mm-y${Math.round(pose.y_mm)}mm-h${Math.round(pose.heading_deg)}deg` : 'nopose';
  return `emss-snapshot-${stampTime(d)}-${where}.png`;
}

/** The caption drawn on the picture. */
export function snapshotCaption(pose: Pose | null, d: Date): string {
  const where = pose ? `x ${Math.round(pose.x_mm)} mm, y ${Math.round(pose.y_mm)} mm, θ ${pose.heading_deg.toFixed(1)}°` : 'no pose yet (not connected)';
  return `emss · ${d.toLocaleString()} · ${where}`;
}

/** The PNG text chunk's keyword for the pose (JSON: x_mm, y_mm, heading_deg, wall_ms). */
export const POSE_KEYWORD = 'emss:pose';

const CRC_TABLE = ((): Uint32Array => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

/** CRC-32 (ISO 3309, as PNG chunks use it). */
export function crc32(bytes: Uint8Array): number {
  let c = 0xffffffff;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xff]! ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const PNG_SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];

/** The PNG with a `tEXt` chunk (keyword, NUL, Latin-1 text) put right after IHDR; throws on a non-PNG. */
export function withTextChunk(png: Uint8Array, keyword: string, text: string): Uint8Array {
  if (png.length < 33 || PNG_SIGNATURE.some((b, i) => png[i] !== b)) throw new Error('not a PNG (the signature is missing)');
  const ihdrEnd = 8 + 8 + 13 + 4; // signature, length + type, IHDR data, CRC
  const body = new TextEncoder().encode(`tEXt${keyword}\0${text}`); // ASCII only: the pose JSON is
  const chunk = new Uint8Array(8 + body.length);
  const dv = new DataView(chunk.buffer);
  dv.setUint32(0, body.length - 4);
  chunk.set(body, 4);
  dv.setUint32(4 + body.length, crc32(body));
  const out = new Uint8Array(png.length + chunk.length);
  out.set(png.subarray(0, ihdrEnd), 0);
  out.set(chunk, ihdrEnd);
  out.set(png.subarray(ihdrEnd), ihdrEnd + chunk.length);
  return out;
}

/** Every `tEXt` chunk of a PNG as keyword → text (the e2e test reads the downloaded snapshot with it). */
export function pngTextChunks(png: Uint8Array): Record<string, string> {
  const out: Record<string, string> = {};
  const dv = new DataView(png.buffer, png.byteOffset, png.byteLength);
  let at = 8;
  while (at + 12 <= png.length) {
    const len = dv.getUint32(at);
    const type = String.fromCharCode(...png.subarray(at + 4, at + 8));
    if (type === 'tEXt') {
      const data = png.subarray(at + 8, at + 8 + len);
      const nul = data.indexOf(0);
      if (nul > 0) out[new TextDecoder('latin1').decode(data.subarray(0, nul))] = new TextDecoder('latin1').decode(data.subarray(nul + 1));
    }
    at += 12 + len;
  }
  return out;
}
