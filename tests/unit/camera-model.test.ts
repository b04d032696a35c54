// The camera's logic without the DOM (interface/camera/camera-model.ts): the stored choice, the
// getUserMedia constraints, the words for each failure, and the snapshot's stamp — its file name and
// the pose in a PNG tEXt chunk whose CRC-32 is checked against the published check values.
import { describe, expect, it } from 'vitest';
import {
  DEFAULT_CAMERA_PREFS,
  POSE_KEYWORD,
  cameraErrorText,
  constraintsOf,
  crc32,
  parseCameraPrefs,
  pngTextChunks,
  snapshotCaption,
  snapshotFileName,
  withTextChunk,
} from '../../web/src/ui/interface/camera/camera-model';

/** The smallest valid PNG: 1×1 grey, as any encoder writes it (IHDR, IDAT, IEND with their CRCs). */
const PNG_1X1 = Uint8Array.from(Buffer.from('iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVQI12NgAAAAAgAB4iG8MwAAAABJRU5ErkJggg==', 'base64'));

function chunks(png: Uint8Array): { type: string; crcOk: boolean }[] {
  const dv = new DataView(png.buffer, png.byteOffset, png.byteLength);
  const out: { type: string; crcOk: boolean }[] = [];
  for (let at = 8; at + 12 <= png.length; ) {
    const len = dv.getUint32(at);
    const body = png.subarray(at + 4, at + 8 + len);
    out.push({ type: String.fromCharCode(...body.subarray(0, 4)), crcOk: crc32(body) === dv.getUint32(at + 8 + len) });
    at += 12 + len;
  }
  return out;
}

describe('the camera model', () => {
  it('CRC-32 gives the published check values', () => {
    expect(crc32(new TextEncoder().encode('123456789'))).toBe(0xcbf43926); // the CRC-32/ISO-HDLC check value
    expect(crc32(new TextEncoder().encode('IEND'))).toBe(0xae426082); // every PNG's last four bytes
    expect(crc32(new Uint8Array())).toBe(0);
  });

  it('the pose goes into the PNG as a tEXt chunk after IHDR, every chunk CRC valid', () => {
    expect(chunks(PNG_1X1).every((c) => c.crcOk)).toBe(true); // the fixture's own CRCs, by its encoder
    const pose = JSON.stringify({ x_mm: 2425.5, y_mm: 2375, heading_deg: 90, wall_ms: 1 });
    const out = withTextChunk(PNG_1X1, POSE_KEYWORD, pose);
    expect(chunks(out).map((c) => c.type)).toEqual(['IHDR', 'tEXt', 'IDAT', 'IEND']);
    expect(chunks(out).every((c) => c.crcOk)).toBe(true);
    expect(pngTextChunks(out)).toEqual({ [POSE_KEYWORD]: pose });
    expect(out.length).toBe(PNG_1X1.length + 12 + POSE_KEYWORD.length + 1 + pose.length);
    expect(() => withTextChunk(new Uint8Array(40), 'k', 'v')).toThrow(/not a PNG/);
  });

  it('the file name carries the time and the pose, rounded to mm and degrees', () => {
    const d = new Date(2026, 11, 16, 21, 30, 5);
    expect(snapshotFileName({ x_mm: 2425.4, y_mm: 2374.6, heading_deg: -89.6 }, d)).toBe('emss-snapshot-20261216-213005-x2425mm-y2375mm-h-90deg.png');
    expect(snapshotFileName(null, d)).toBe('emss-snapshot-20261216-213005-nopose.png');
    expect(snapshotCaption({ x_mm: 2425.4, y_mm: 2374.6, heading_deg: 12.34 }, d)).toContain('x 2425 mm, y 2375 mm, θ 12.3°');
  });

  it('the stored choice is made valid, field by field', () => {
    expect(parseCameraPrefs(null)).toEqual(DEFAULT_CAMERA_PREFS);
    expect(parseCameraPrefs('{oops')).toEqual(DEFAULT_CAMERA_PREFS);
    expect(parseCameraPrefs(JSON.stringify({ on: true, deviceId: 'abc', resolution: '1280x720' }))).toEqual({ on: true, deviceId: 'abc', resolution: '1280x720' });
    expect(parseCameraPrefs(JSON.stringify({ on: 'yes', deviceId: 7, resolution: '4k' }))).toEqual(DEFAULT_CAMERA_PREFS);
  });

  it('constraints: the chosen device exactly, the size ideally, no audio', () => {
    expect(constraintsOf({ on: true, deviceId: 'abc', resolution: '320x240' })).toEqual({ audio: false, video: { deviceId: { exact: 'abc' }, width: { ideal: 320 }, height: { ideal: 240 } } });
    expect(constraintsOf(DEFAULT_CAMERA_PREFS)).toEqual({ audio: false, video: { width: { ideal: 640 }, height: { ideal: 480 } } });
  });

  it('each failure is said with what to do', () => {
    const e = (name: string) => Object.assign(new Error('x'), { name });
    expect(cameraErrorText(e('NotAllowedError'))).toMatch(/permission was refused.*Start camera again/);
    expect(cameraErrorText(e('NotFoundError'))).toMatch(/No camera was found/);
    expect(cameraErrorText(e('NotReadableError'))).toMatch(/in use by another program/);
    expect(cameraErrorText({ name: 'NoMediaDevices' })).toMatch(/secure origin/);
    expect(cameraErrorText(new Error('boom'))).toBe('The camera could not be started: boom.');
  });
});
