// The Camera panel in a real Chromium: its fake camera (a moving test pattern) stands in for the
// robot's, started from the panel like a user would; the picture appears beside the viewport and in the
// Present view's corner; a snapshot downloads a PNG whose name and tEXt chunk carry the robot's pose.
// A refused permission and a machine with no camera each get their message.
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import type { AppPage } from './support/browser';
import { openConnected } from './support/app';
import { until } from './support/wait';
import { POSE_KEYWORD, pngTextChunks } from '../../web/src/ui/interface/camera/camera-model';
import { mcapRecords } from '../../web/src/recording/reader';
import { CAMERA_EVERY_MS, TOPIC, fromBase64 } from '../../web/src/recording/format';

const FAKE_CAMERA = ['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream'];

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

describe('the Camera panel', () => {
  it('shows the camera beside the viewport and in the Present view, and saves pose-stamped snapshots', async () => {
    app = await openConnected('#/interface', { args: FAKE_CAMERA });
    const { page, context } = app;
    await page.selectOption('#camera-resolution', '640x480');
    await page.click('#camera-start');
    await until(page, () => (document.getElementById('camera-video') as HTMLVideoElement).videoWidth > 0);
    await until(page, () => / px/.test(document.getElementById('camera-status')!.textContent ?? ''));
    expect(await page.locator('#camera-status').innerText()).toContain('640×480');
    // Beside the viewport: to its right, in the same row.
    const vp = (await page.locator('[data-viewport="1"]').boundingBox())!;
    const pic = (await page.locator('#camera-picture').boundingBox())!;
    expect(pic.x).toBeGreaterThanOrEqual(vp.x + vp.width - 1);
    expect(pic.y).toBeLessThan(vp.y + vp.height);
    // The picture is a picture: the fake camera's pattern is not one flat colour.
    const spread = await page.evaluate(() => {
      const v = document.getElementById('camera-video') as HTMLVideoElement;
      const c = Object.assign(document.createElement('canvas'), { width: v.videoWidth, height: v.videoHeight });
      const ctx = c.getContext('2d')!;
      ctx.drawImage(v, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      let lo = 255;
      let hi = 0;
      for (let i = 0; i < d.length; i += 4 * 97) {
        lo = Math.min(lo, d[i]!);
        hi = Math.max(hi, d[i]!);
      }
      return hi - lo;
    });
    expect(spread).toBeGreaterThan(50);
    await app.screenshot('interface-camera');
    // The device list names the camera once permitted; another resolution restarts it at that size.
    expect(await page.locator('#camera-device option').allInnerTexts()).toContain('fake_device_0');
    await page.selectOption('#camera-resolution', '320x240');
    await until(page, () => (document.getElementById('camera-video') as HTMLVideoElement).videoWidth === 320);
    await until(page, () => /320×240 px/.test(document.getElementById('camera-status')!.textContent ?? ''));
    await page.selectOption('#camera-resolution', '640x480');
    await until(page, () => (document.getElementById('camera-video') as HTMLVideoElement).videoWidth === 640);

    const pose = await page.evaluate(() => (window as any).__emss.snapshot().pose);
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#camera-snapshot')]);
    const name = download.suggestedFilename();
    const m = /^emss-snapshot-\d{8}-\d{6}-x(-?\d+)mm-y(-?\d+)mm-h(-?\d+)deg\.png$/.exec(name);
    expect(m, name).not.toBeNull();
    // The robot stands still (no task, no joystick): the stamp is its pose.
    expect(Number(m![1])).toBe(Math.round(pose.x_mm));
    expect(Number(m![2])).toBe(Math.round(pose.y_mm));
    expect(Number(m![3])).toBe(Math.round(pose.heading_deg));
    const png = new Uint8Array(readFileSync((await download.path())!));
    expect([...png.subarray(0, 8)]).toEqual([137, 80, 78, 71, 13, 10, 26, 10]);
    const dv = new DataView(png.buffer, png.byteOffset);
    expect(dv.getUint32(16)).toBe(640); // IHDR width: the camera's
    expect(dv.getUint32(20)).toBeGreaterThan(480); // its height and the caption's band
    const meta = JSON.parse(pngTextChunks(png)[POSE_KEYWORD]!);
    expect(meta.x_mm).toBeCloseTo(pose.x_mm, 3);
    expect(meta.y_mm).toBeCloseTo(pose.y_mm, 3);
    expect(meta.heading_deg).toBeCloseTo(pose.heading_deg, 3);
    // The browser decodes the saved file (the inserted chunk did not break it).
    const decoded = await page.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const bmp = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      return [bmp.width, bmp.height];
    }, Buffer.from(png).toString('base64'));
    expect(decoded[0]).toBe(640);

    // The Present view puts the same camera in its corner.
    const [present] = await Promise.all([context.waitForEvent('page'), page.click('#open-present')]);
    await until(present, () => (window as any).__emssPresent?.pip().on && (window as any).__emssPresent.pip().width > 0);
    expect(await present.locator('#present-pip').isVisible()).toBe(true);
    await present.screenshot({ path: 'artifacts/e2e/present-with-camera.png' });
    // Stopped in the Interface: gone from the Present view too.
    await page.click('#camera-stop');
    await until(present, () => !(window as any).__emssPresent.pip().on);
    expect(app.errors).toEqual([]);
  });

  it('says so when the camera permission is refused', async () => {
    app = await openConnected('#/interface', { args: ['--use-fake-device-for-media-stream', '--deny-permission-prompts'] });
    await app.page.click('#camera-start');
    await until(app.page, () => document.getElementById('camera-status')?.dataset.error === 'true');
    expect(await app.page.locator('#camera-status').innerText()).toContain('Camera permission was refused');
    expect(await app.page.locator('#camera-picture').isHidden()).toBe(true);
    expect(await app.page.locator('#camera-snapshot').isDisabled()).toBe(true);
    expect(app.errors).toEqual([]);
  });

  it('says so when there is no camera', async () => {
    app = await openConnected('#/interface', { args: ['--use-fake-ui-for-media-stream'] }); // permission given, but this machine has no camera
    await app.page.click('#camera-start');
    await until(app.page, () => document.getElementById('camera-status')?.dataset.error === 'true');
    expect(await app.page.locator('#camera-status').innerText()).toContain('No camera was found');
    expect(app.errors).toEqual([]);
  });

  it('puts a still into a running recording every few seconds, as small foxglove.CompressedImage JPEGs', async () => {
    app = await openConnected('#/interface', { args: FAKE_CAMERA });
    const { page } = app;
    // No File System Access API: the recording downloads at Stop.
    await page.evaluate(() => delete (window as unknown as { showSaveFilePicker?: unknown }).showSaveFilePicker);
    await page.click('#camera-start');
    await until(page, () => (document.getElementById('camera-video') as HTMLVideoElement).videoWidth > 0);
    await page.click('#record');
    await until(page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording:'));
    const t0 = Date.now();
    await page.waitForTimeout(3 * CAMERA_EVERY_MS + 500);
    const download = page.waitForEvent('download', { timeout: 30_000 });
    await page.click('#record'); // Stop recording
    const file = join(mkdtempSync(join(tmpdir(), 'emss-cam-')), 'session.mcap');
    await (await download).saveAs(file);
    const seconds = (Date.now() - t0) / 1000;
    const records = await mcapRecords(new Uint8Array(readFileSync(file)));
    const channel = records.find((r) => r.type === 'Channel' && r.topic === TOPIC.camera);
    const stills = records.filter((r) => r.type === 'Message' && channel?.type === 'Channel' && r.channelId === channel.id);
    // One every CAMERA_EVERY_MS of recording (the first after one interval); a loaded machine may lose one at the edges.
    expect(stills.length).toBeGreaterThanOrEqual(2);
    expect(stills.length).toBeLessThanOrEqual(Math.ceil(seconds / (CAMERA_EVERY_MS / 1000)) + 1);
    const sizes: number[] = [];
    for (const m of stills) {
      if (m.type !== 'Message') continue;
      const v = JSON.parse(new TextDecoder().decode(m.data)) as { format: string; data: string };
      expect(v.format).toBe('jpeg');
      const jpeg = fromBase64(v.data);
      expect([jpeg[0], jpeg[1], jpeg[jpeg.length - 2], jpeg[jpeg.length - 1]]).toEqual([0xff, 0xd8, 0xff, 0xd9]);
      expect(jpeg.length).toBeGreaterThan(1000); // a picture, not an empty canvas
      expect(jpeg.length).toBeLessThan(40_000); // small enough for the recording's size budget
      sizes.push(jpeg.length);
    }
    console.log(`camera stills in the recording: ${stills.length} in ${seconds.toFixed(1)} s, ${sizes.join(', ')} B`);
    expect(app.errors).toEqual([]);
  });
});
