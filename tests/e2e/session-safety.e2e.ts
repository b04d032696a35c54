// "A real Create is safe with emss… no session data is lost": settings that turn a safety off ask in
// an in-page dialog and stay named in a banner; a map PNG whose header claims too many pixels is refused
// with the limit named while the old map stays; a reload offers the saved session back, and Restore
// puts the robot's tracked pose, the queue, the log and the heat and robot maps back.
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { poll, until, WAIT_MS } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

const ESTOP = 'emss_controller.emergency_stop_enabled';

/** Signature + IHDR claiming w×h px: 33 bytes, no image data. */
function pngHeaderClaiming(w: number, h: number): Buffer {
  const b = Buffer.alloc(33);
  Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]).copy(b, 0);
  b.writeUInt32BE(13, 8);
  b.write('IHDR', 12, 'latin1');
  b.writeUInt32BE(w, 16);
  b.writeUInt32BE(h, 20);
  b[24] = 8;
  b[25] = 6;
  return b;
}

async function connected(a: AppPage): Promise<void> {
  await a.page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: WAIT_MS });
  await a.page.waitForFunction(() => !!(window as any).__emss.snapshot()?.pose, undefined, { timeout: WAIT_MS });
}

describe('a real Create is safe, and no session data is lost', () => {
  it('turning a safety off asks in the page; declining keeps the old value; the banner names what is off', async () => {
    app = await openApp('#/interface?autoconnect=0');
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emssEditors?.ready(), undefined, { timeout: WAIT_MS });
    const banner = page.locator('#safety-off-banner');
    expect(await banner.isHidden()).toBe(true);
    await page.click('#settings-editor > summary');
    await page.fill('#settings-editor input[type=search]', 'emergency_stop_enabled');
    const box = page.locator(`#settings-editor input[data-setting="${ESTOP}"]`);
    await box.waitFor({ state: 'visible' });
    // Decline: the value stays, nothing is saved, no banner.
    await box.click();
    await page.locator('#confirm-dialog').waitFor({ state: 'visible' });
    expect(await page.textContent('#confirm-dialog')).toContain(ESTOP);
    await page.click('#confirm-dialog-no');
    await expect.poll(() => box.isChecked()).toBe(true);
    expect(await page.evaluate(() => (window as any).__emssEditors.settings())).toEqual({});
    expect(await banner.isHidden()).toBe(true);
    // Confirm: applied, and the banner says so.
    await box.click();
    await page.click('#confirm-dialog-yes');
    await expect.poll(() => banner.textContent()).toContain(ESTOP);
    expect(await page.evaluate(() => (window as any).__emssEditors.settings())).toEqual({ [ESTOP]: false });
    // Full mode: the same dialog (not window.confirm); Cancel leaves it off.
    const full = page.locator('input[aria-label="Full mode"]');
    await full.click();
    await page.click('#confirm-dialog-no');
    await expect.poll(() => full.isChecked()).toBe(false);
    expect(await banner.textContent()).not.toContain('Full mode');
    await full.click();
    await page.click('#confirm-dialog-yes');
    await expect.poll(() => banner.textContent()).toContain('Full mode');
    expect(await full.isChecked()).toBe(true);
    await app.screenshot('safety-off-banner');
    // Back on: the banner goes.
    await box.click();
    await full.click();
    await expect.poll(() => banner.isHidden()).toBe(true);
    // The watchdog cannot be made longer than 1 s.
    await page.fill('#settings-editor input[type=search]', 'watchdog');
    const wd = page.locator('#settings-editor input[data-setting="controller.watchdog_ms"]');
    await wd.fill('5000');
    await wd.dispatchEvent('change');
    await expect.poll(() => page.textContent('#settings-editor [data-key="controller.watchdog_ms"] .ed-error')).toMatch(/value 5000 .*\[50, 1000\] ms/);
    expect(app.errors).toEqual([]);
  });

  it('a PNG whose header claims 100000×100000 px is refused naming the limit, and the old map stays', async () => {
    app = await openApp('#/interface?map=aws_small_house');
    const { page } = app;
    await connected(app);
    await page.click('#disconnect');
    await until(page, () => (window as any).__emss.link() !== 'connected');
    await page.setInputFiles('input[aria-label="Own map PNG"]', { name: 'huge.png', mimeType: 'image/png', buffer: pngHeaderClaiming(100_000, 100_000) });
    const status = page.locator('#own-map-status');
    await expect.poll(() => status.textContent()).toMatch(/huge\.png is 100000×100000 px .*16384 px a side .*16777216 px in all.*The map stays aws_small_house/);
    expect(await page.evaluate(() => (window as any).__emss.plan())).toBe('aws_small_house');
    expect(await page.evaluate(() => (document.querySelector('input[aria-label="Own map PNG"]') as HTMLInputElement).files?.length ?? 0)).toBe(0);
    // The next connect uses the map that stayed.
    await page.click('#connect');
    await connected(app);
    expect(await page.evaluate(() => (window as any).__emss.plan())).toBe('aws_small_house');
    expect(app.errors).toEqual([]);
  });

  it('after a reload the saved session is offered; Restore puts back the pose, the queue, the log and the heat and robot maps', async () => {
    app = await openApp('#/interface?map=aws_small_house');
    const { page } = app;
    await connected(app);
    const start = await page.evaluate(() => (window as any).__emss.snapshot().pose);
    // The joystick message is a dead-man's handle: it is repeated while driving.
    await page.evaluate(() => ((window as any).__drive = setInterval(() => (window as any).__emss.drive(0, 1), 100)));
    await until(page, (p: { x_mm: number; y_mm: number }) => {
      const q = (window as any).__emss.snapshot()?.pose;
      return q && Math.hypot(q.x_mm - p.x_mm, q.y_mm - p.y_mm) > 350;
    }, start);
    await page.evaluate(() => {
      clearInterval((window as any).__drive);
      (window as any).__emss.drive(0, 0);
    });
    await until(page, () => {
      const w = (window as any).__emss.snapshot()?.wheels;
      return w && w.left_mm_s === 0 && w.right_mm_s === 0;
    });
    await page.evaluate(() => (window as any).__emssEditors.addTask('test-move', { pattern: 'square' }, false));
    // Wait for the throttled save to hold the stopped pose and the queued task.
    await until(page, () => {
      const s = (window as any).__emss.savedSession();
      const p = (window as any).__emss.snapshot()?.pose;
      return s && p && s.tasks.length === 1 && Math.abs(s.pose.x_mm - p.x_mm) < 0.5 && Math.abs(s.pose.y_mm - p.y_mm) < 0.5;
    });
    // …and the maps as the page shows them now (the robot is parked: they no longer change).
    await until(page, () => {
      const e = (window as any).__emss;
      const m = e.savedSession()?.maps;
      return m && m.blob.length > 0 && m.heat_version === e.heat().version && m.exploration_version === e.exploration().version;
    });
    const saved = await page.evaluate(() => (window as any).__emss.savedSession());
    expect(Math.hypot(saved.pose.x_mm - start.x_mm, saved.pose.y_mm - start.y_mm)).toBeGreaterThan(300);
    const mapsBefore: { heat: string[]; exploration: string[] } = await page.evaluate(() => (window as any).__emss.mapTiles());
    const knownBefore: number = await page.evaluate(() => (window as any).__emss.exploration().known_cells);
    expect(mapsBefore.heat.length).toBeGreaterThan(0);
    expect(knownBefore).toBeGreaterThan(0);

    // The page's own opening connect is held loading its map until Restore has been clicked: the two
    // connects overlap, as they do on a slow machine, and the restored one must win.
    let releaseMap: () => void = () => undefined;
    const mapHeld = new Promise<void>((r) => (releaseMap = r));
    await page.route('**/maps/aws_small_house.png', async (route) => {
      await mapHeld;
      await route.continue();
    });
    await page.reload();
    const offer = page.locator('#restore-offer');
    await offer.waitFor({ state: 'visible', timeout: WAIT_MS });
    const text = (await offer.textContent())!;
    expect(text).toMatch(/^Restore the session of \d\d:\d\d\? \(map aws_small_house, pose x \d+ mm, y \d+ mm, θ -?\d+°, 1 task/);
    expect(text).toMatch(/heat and robot maps \(\d+ KiB\)/);
    await page.click('#restore-session');
    await new Promise((r) => setTimeout(r, 300));
    releaseMap();
    // Polled from here so a failure says where the robot was and what the page logged.
    const p = saved.pose as { x_mm: number; y_mm: number; heading_deg: number };
    await poll(
      () => page.evaluate(() => {
        const s = (window as any).__emss;
        return { link: s.link(), pose: s.snapshot()?.pose ?? null, truth: s.truth?.() ?? null, frames: s.snapshot()?.frames ?? null, log: String(s.history()).split('\n').slice(-8) };
      }),
      (v) => v.link === 'connected' && v.pose !== null && Math.abs(v.pose.x_mm - p.x_mm) < 1 && Math.abs(v.pose.y_mm - p.y_mm) < 1 && Math.abs(v.pose.heading_deg - p.heading_deg) < 0.5,
      WAIT_MS,
      `the restored pose ${JSON.stringify(p)}`,
    );
    // The restored Core imported the maps before its first frame: the Heat and Exploration layers hold
    // every tile they held before the reload, with the robot parked where it was.
    await until(page, (before: { heat: string[]; exploration: string[] }) => {
      const e = (window as any).__emss;
      const now = e.mapTiles();
      return e.heat().version > 0 && before.heat.every((k) => now.heat.includes(k)) && before.exploration.every((k) => now.exploration.includes(k));
    }, mapsBefore);
    const restored = await page.evaluate(() => ({ tiles: (window as any).__emss.mapTiles(), known: (window as any).__emss.exploration().known_cells, heatVersion: (window as any).__emss.snapshot().heat_version }));
    expect(restored.tiles.heat).toEqual(mapsBefore.heat);
    expect(restored.known).toBeGreaterThanOrEqual(knownBefore);
    expect(restored.heatVersion).toBeGreaterThanOrEqual(saved.maps.heat_version);
    await until(page, () => {
      const t = (window as any).__emssEditors.tasks();
      return t.length === 1 && t[0].name === 'test-move' && t[0].state === 'Waiting';
    });
    const history: string = await page.evaluate(() => (window as any).__emss.history());
    expect(history).toContain('Emulator on aws_small_house'); // a line from before the reload
    expect(history).toContain('restored the session');
    await app.screenshot('session-restored');
    expect(app.errors).toEqual([]);
  });
});
