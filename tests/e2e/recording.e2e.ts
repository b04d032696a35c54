// Issue 13 in Chromium: Record before Connect, drive a discovery task on the emulator, Stop — the
// browser downloads an MCAP file (read back here with @mcap/core); opened again through the file
// picker it replays with no robot (as fast as possible), and the replayed Core's maps are the recorded
// ones byte for byte, the viewport and History showing the run. `#/replay?file=demo.mcap` plays the
// bundled demo at 1×.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { coreTime, frames, until } from './support/wait';
import { readRecording } from '../../web/src/recording/reader';
import { parseMapsBlob } from '../../web/src/recording/format';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/** The browser has no File System Access API here, so the recording is downloaded at Stop. */
const NO_PICKER = (): void => {
  delete (window as unknown as { showSaveFilePicker?: unknown }).showSaveFilePicker;
};

const digest = (a: AppPage): Promise<string | null> => a.page.evaluate(() => (window as any).__emss.mapsDigest());

describe('recording and replay in the Interface', () => {
  it('records an emulator session, downloads it, and its replay rebuilds the maps byte for byte', async () => {
    app = await openApp('#/interface?autoconnect=0', { initScript: NO_PICKER });
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emssEditors?.ready(), undefined, { timeout: 30_000 });
    await page.getByLabel('Map', { exact: true }).selectOption('turtlebot3_world');
    await page.click('#record');
    await until(page, () => document.querySelector('#record-status')?.textContent?.includes('next Connect'));
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    await until(page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording:')).catch(async (e) => {
      console.log('DEBUG', await page.textContent('#record-status'), app!.errors, await page.evaluate(() => (window as any).__emss.history()));
      throw e;
    });

    await page.selectOption('#task-kind', 'discovery');
    await page.click('#task-add');
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'discovery' && t.state === 'Running'), undefined, { timeout: 30_000 });
    await coreTime(page, 8000);

    // Disconnect ends the recording with the Core's last state (and stops the robot); the file downloads.
    const download = page.waitForEvent('download', { timeout: 30_000 });
    await page.click('#record'); // Stop recording
    const file = join(mkdtempSync(join(tmpdir(), 'emss-rec-')), 'session.mcap');
    await (await download).saveAs(file);
    await until(page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording saved'));
    await page.click('#disconnect');
    await page.waitForFunction(() => (window as any).__emss?.link() === 'idle', undefined, { timeout: 30_000 });

    const bytes = new Uint8Array(readFileSync(file));
    const rec = await readRecording(bytes);
    console.log(`recorded ${bytes.length} bytes, ${rec.durationMs.toFixed(0)} ms, ${rec.events.length} Core inputs; channels ${rec.channels.map((c) => c.topic).join(' ')}`);
    expect(rec.start).toMatchObject({ source: 'emss-web', mid_session: false, map: { name: 'turtlebot3_world' } });
    expect(rec.events.some((e) => e.kind === 'input' && e.input.op === 'add_task')).toBe(true);
    expect(rec.durationMs).toBeGreaterThan(7000);
    const recordedDigest = createHash('sha256').update(rec.finalMaps!).digest('hex');

    // Open it again through the file picker, as fast as possible.
    await page.selectOption('#replay-speed', 'max');
    await page.setInputFiles('#replay-file', file);
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    await until(page, () => !(document.querySelector('#replay-controls') as HTMLElement).hidden);
    await until(page, () => document.querySelector('#replay-controls')?.getAttribute('data-done') === 'true', undefined, 60_000);
    await frames(page, 3);
    expect(await digest(app)).toBe(recordedDigest);
    // The panels and the viewport show the replayed run: the task in the log, the robot map drawn.
    const history = await page.evaluate(() => (window as any).__emss.history());
    expect(history).toMatch(/discovery/);
    // The page's robot map holds as many known cells as the recorded Core's map at the end.
    const expl = parseMapsBlob(rec.finalMaps!)!.find((m) => m.tag === 'EXPL')!;
    const recordedKnown = expl.tiles.reduce((n, t) => n + t.cells.filter((c) => c !== 0).length, 0);
    expect(recordedKnown).toBeGreaterThan(20);
    const known = await page.evaluate(() => (window as any).__emss.exploration().known_cells);
    expect(known).toBe(recordedKnown);
    expect(await page.textContent('#link-status')).toMatch(/Replaying/);
    await app.screenshot('recording-replay-end');

    // A seek back to the start re-runs the recording: the robot map starts over, then grows again.
    await page.$eval('#replay-seek', (el) => {
      (el as HTMLInputElement).value = '0';
      el.dispatchEvent(new Event('change'));
    });
    await page.click('#replay-play');
    await until(page, () => document.querySelector('#replay-controls')?.getAttribute('data-done') === 'true', undefined, 60_000);
    expect(await digest(app)).toBe(recordedDigest);
    expect(app.errors).toEqual([]);
  }, 180_000);

  it('a recording worker that fails ends the recording with a clear error; the Core and the robot go on', async () => {
    app = await openApp('#/interface?autoconnect=0', { initScript: NO_PICKER });
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emssEditors?.ready(), undefined, { timeout: 30_000 });
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    const status = (): Promise<string | null> => page.textContent('#record-status');

    // An error that escapes the recording worker (a crash): the core worker must not take it for its own.
    await page.click('#record');
    await until(page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording:'));
    await page.evaluate(() => (window as any).__emss.sendRaw({ type: 'test-record-fault', kind: 'throw', message: 'uncaught: injected by recording.e2e' }));
    await until(page, () => document.querySelector('#record-status')?.textContent?.includes('The recording stopped'));
    expect(await status()).toMatch(/^The recording stopped: the recording worker failed: .*injected by recording\.e2e.*The robot and the Core were not affected/);
    const t0 = await page.evaluate(() => (window as any).__emss.snapshot()?.time_ms as number);
    await page.evaluate(() => (window as any).__emss.drive(0, 0.5));
    await coreTime(page, 1500);
    expect(await page.evaluate(() => (window as any).__emss.link())).toBe('connected');
    const snap = await page.evaluate(() => (window as any).__emss.snapshot());
    expect(snap.time_ms).toBeGreaterThan(t0 + 1000);
    expect(await page.textContent('#record')).toMatch(/Record/);

    // A failure inside the writer (caught there): the file up to it is ended properly and downloaded.
    await page.click('#record');
    await until(page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording:'));
    // Past the first hand-over (every 10 s): what reached the writer before the failure is in the file.
    await coreTime(page, 12_000);
    const download = page.waitForEvent('download', { timeout: 30_000 });
    await page.evaluate(() => (window as any).__emss.sendRaw({ type: 'test-record-fault', kind: 'throw', message: 'injected by recording.e2e' }));
    const file = join(mkdtempSync(join(tmpdir(), 'emss-rec-')), 'failed.mcap');
    await (await download).saveAs(file);
    await until(page, () => document.querySelector('#record-status')?.textContent?.includes('Recording saved'));
    expect(await status()).toMatch(/the recording worker failed: injected by recording\.e2e\..*saved as a complete file/);
    const rec = await readRecording(new Uint8Array(readFileSync(file)));
    expect(rec.complete).toBe(true);
    expect(rec.start.mid_session).toBe(true);
    expect(rec.events.filter((e) => e.kind === 'tick').length).toBeGreaterThan(20);
    expect(await page.evaluate(() => (window as any).__emss.link())).toBe('connected');
    // The page's own errors: the two recording failures it logged, nothing else.
    expect(app.errors.filter((e) => !/recording/i.test(e))).toEqual([]);
  }, 120_000);

  it('#/replay?file=demo.mcap plays the bundled demo with no robot, at 1×', async () => {
    app = await openApp('#/replay?file=demo.mcap');
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    expect(page.url()).toMatch(/#\/interface$/);
    await until(page, () => !(document.querySelector('#replay-controls') as HTMLElement).hidden);
    await until(page, () => (window as any).__emss.plan() === 'turtlebot3_world');
    const t0 = await page.textContent('#replay-time');
    await coreTime(page, 2000);
    const pose = await page.evaluate(() => (window as any).__emss.snapshot()?.pose);
    expect(pose).toBeTruthy();
    expect(await page.textContent('#replay-time')).not.toBe(t0);
    // The page's commands do not reach the replayed Core: it does what the recorded one did.
    await page.evaluate(() => (window as any).__emss.drive(0, 1));
    await coreTime(page, 500);
    const joystick = await page.evaluate(() => (window as any).__emss.snapshot()?.joystick);
    expect(joystick).not.toEqual([0, 1]);
    await page.click('#replay-play'); // pause
    await until(page, () => document.querySelector('#replay-play')?.textContent === 'Play');
    expect(app.errors).toEqual([]);
  }, 90_000);
});
