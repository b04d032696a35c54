// The Interface in a real Chromium against the emulated Create (core and emulator in their workers):
// it opens connected, the keyboard drives, the heat map paints, walls stop the robot, E-STOP stops it,
// and a pulled cable is reported. Screenshots go to artifacts/e2e/.
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage, type CanvasPixels } from './support/browser';
import { openConnected, type Pose } from './support/app';
import { openWithFakeSerialPort } from './support/fake-serial';
import { WAIT_MS, coreTime, frames, poll, robotStopped, until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

interface Sample {
  t: number;
  pose: Pose | null;
  truth: Pose | null;
  wheels: { left_mm_s: number; right_mm_s: number } | null;
}

/** No ramp: the held key is full forward at once, so "as far as the speed says" is a clean product. */
async function noRamp(a: AppPage): Promise<void> {
  for (const label of ['Acceleration', 'Deceleration']) {
    const input = a.page.locator(`input[aria-label^="${label}"]`);
    await input.fill('0');
    await input.dispatchEvent('change');
  }
}

async function startSampling(a: AppPage): Promise<void> {
  await a.page.evaluate(() => {
    const w = window as any;
    w.__samples = [];
    w.__sampler = setInterval(() => {
      const s = w.__emss.snapshot();
      w.__samples.push({ t: performance.now(), pose: s?.pose ?? null, truth: w.__emss.truth(), wheels: s?.wheels ?? null });
    }, 20);
  });
}

async function stopSampling(a: AppPage): Promise<Sample[]> {
  return a.page.evaluate(() => {
    const w = window as any;
    clearInterval(w.__sampler);
    return w.__samples as Sample[];
  });
}

const dist = (a: Pose, b: Pose): number => Math.hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);

/** Only the heat layer on viewport 1, centred on the robot at 0.1 px/mm or closer, so its pixels are the heat map's. */
async function onlyHeat(a: AppPage): Promise<void> {
  for (const layer of ['grid', 'physical', 'exploration', 'objects']) {
    const box = a.page.locator(`[data-viewport="1"] input[data-layer="${layer}"]`);
    if (await box.isChecked()) await box.uncheck();
  }
  await a.page.click('[data-viewport="1"] button:has-text("Find Robot")');
  await frames(a.page); // drawn through the new camera
}

function count(p: CanvasPixels, pred: (r: number, g: number, b: number) => boolean): number {
  let n = 0;
  for (let i = 0; i < p.data.length; i += 4) if (pred(p.data[i]!, p.data[i + 1]!, p.data[i + 2]!)) n++;
  return n;
}
// The heat is drawn with alpha = heat over the dark floor (#0b1015), so a faint spot is a small lift of
// one channel: these say "clearly greener / redder than the floor", which the floor itself never is.
const green = (r: number, g: number, b: number): boolean => g > r + 25 && g > b + 20;
const red = (r: number, g: number, b: number): boolean => r > g + 25 && r > b + 20;

/**
 * A fake `navigator.serial` for the page (the chooser) and, by rewriting the core worker's module as Vite
 * serves it, for the core worker too (where the port is opened). `mode`: 'denied' → open fails as Chromium
 * fails on a port without permission; 'silent' → the port opens and the robot never says a word.
 */
function openWithFakeSerial(mode: 'denied' | 'silent'): Promise<AppPage> {
  return openWithFakeSerialPort(`
    if (${JSON.stringify(mode)} === 'denied') throw new DOMException('Failed to open serial port.', 'NetworkError');
    this.readable = new ReadableStream({ start() {} });
    this.writable = new WritableStream({ write() {} });
  `);
}

describe('emss Interface with a Create over (fake) WebSerial', () => {
  it('a port that cannot be opened gives the permission/dialout message, and Connect works again', async () => {
    app = await openWithFakeSerial('denied');
    const { page } = app;
    await page.selectOption('select[aria-label="Transport"]', 'serial');
    await page.click('#connect');
    await page.waitForFunction(() => document.querySelector('#link-status')?.getAttribute('data-state') === 'error', undefined, { timeout: 30_000 });
    expect(await page.textContent('#link-status')).toMatch(/dialout/);
    expect(await page.isEnabled('#connect')).toBe(true);
    await app.screenshot('interface-serial-denied');
    expect(app.errors).toEqual([]);
  });

  it('a robot that never answers: after a second, the power-and-cable message', async () => {
    app = await openWithFakeSerial('silent');
    const { page } = app;
    await page.selectOption('select[aria-label="Transport"]', 'serial');
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss.link() === 'connecting', undefined, { timeout: 30_000 });
    // The one-second answer timeout is the page's (its message says so); the test only waits for its outcome.
    await until(page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'error');
    expect(await page.textContent('#link-status')).toMatch(/did not answer within a second.*power.*cable/s);
    expect(await page.isEnabled('#connect')).toBe(true);
    await app.screenshot('interface-serial-silent');
    expect(app.errors).toEqual([]);
  });
});

describe('emss Interface on the emulator', () => {
  it('opens connected to the emulator and shows the raw bytes in the Serial Port panel', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    expect(await page.textContent('#link-status')).toContain('Connected (emulator)');
    await page.click('#tab-serial');
    await page.waitForFunction(() => (document.querySelector('pre.hex[data-dir="rx"]')?.textContent ?? '').length > 40);
    const rx = (await page.textContent('pre.hex[data-dir="rx"]'))!;
    const tx = (await page.textContent('pre.hex[data-dir="tx"]'))!;
    expect(rx).toMatch(/\b13\b/); // 19 = 0x13, the stream frame header
    expect(tx).toMatch(/^80 83/); // Start (128), Safe (131) first
    expect(await page.textContent('.serial-rates')).toMatch(/rx [1-9]\d* B\/s/);
    await app.screenshot('interface-connected-serial');
    expect(app.errors).toEqual([]);
  });

  it('holding Up for one second drives about as far as the wheel speed says, and paints a green trail', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    await noRamp(app);
    await page.locator('[data-viewport="1"] canvas').click(); // focus the page, not a form control
    await until(page, () => document.activeElement === document.body || document.activeElement?.tagName === 'CANVAS');
    await startSampling(app);
    const t0 = await page.evaluate(() => performance.now());
    await page.keyboard.down('ArrowUp');
    // The stimulus, not a wait: the key is held for about a second; what is checked is measured (held_s).
    await page.waitForTimeout(1000);
    await page.keyboard.up('ArrowUp');
    const held_s = ((await page.evaluate(() => performance.now())) - t0) / 1000;
    await robotStopped(page);
    const samples = (await stopSampling(app)).filter((s) => s.pose && s.wheels && s.truth);
    const first = samples[0]!;
    const last = samples[samples.length - 1]!;
    // What the speed says: the integral of the commanded mean wheel speed over the samples.
    let said = 0;
    let vmax = 0;
    for (let i = 1; i < samples.length; i++) {
      const w = samples[i - 1]!.wheels!;
      const v = (w.left_mm_s + w.right_mm_s) / 2;
      vmax = Math.max(vmax, v);
      said += (v * (samples[i]!.t - samples[i - 1]!.t)) / 1000;
    }
    const tracked = dist(first.pose!, last.pose!);
    const truth = dist(first.truth!, last.truth!);
    console.log(`Up for 1 s: top speed ${vmax.toFixed(0)} mm/s, speed × time ${said.toFixed(0)} mm, tracked ${tracked.toFixed(0)} mm, true ${truth.toFixed(0)} mm`);
    expect(vmax).toBeGreaterThan(50);
    // No ramp: top speed for as long as the key was held (the key-to-wheel latency is a frame or two).
    const expected = vmax * held_s;
    console.log(`held ${held_s.toFixed(3)} s → top speed × held time ${expected.toFixed(0)} mm`);
    expect(Math.abs(tracked - expected)).toBeLessThan(0.2 * expected);
    // The commanded speeds the page saw, integrated, tell the same story (coarser: display-rate samples).
    expect(Math.abs(tracked - said)).toBeLessThan(0.25 * said + 30);
    expect(Math.abs(truth - tracked)).toBeLessThan(0.1 * tracked + 20);
    // The robot drove forward: heading 0 is +x.
    expect(last.pose!.x_mm - first.pose!.x_mm).toBeGreaterThan(0.9 * tracked);
    // Green open area on the canvas along the path.
    await onlyHeat(app);
    const px = await app.canvasPixels('[data-viewport="1"] canvas');
    const g = count(px, green);
    console.log(`green heat pixels: ${g}`);
    expect(g).toBeGreaterThan(50);
    expect(count(px, red)).toBe(0);
    await app.screenshot('interface-green-trail');
    expect(app.errors).toEqual([]);
  });

  it('driving into a wall shows red and the robot stops', async () => {
    app = await openConnected('#/interface?map=nav2_depot', { truth: true }); // a wall 1.8 m ahead of the start
    const { page } = app;
    await noRamp(app);
    await page.locator('[data-viewport="1"] canvas').click();
    await page.keyboard.down('ArrowUp');
    // Wait (holding Up) until the robot has stood still for half a second.
    await page.waitForFunction(
      () => {
        const w = window as any;
        const t = w.__emss.truth();
        const now = performance.now();
        w.__still ??= { t: now, p: t };
        if (Math.hypot(t.x_mm - w.__still.p.x_mm, t.y_mm - w.__still.p.y_mm) > 2) w.__still = { t: now, p: t };
        return now - w.__still.t > 500 && t.x_mm > 14675 + 500;
      },
      undefined,
      { timeout: 30_000, polling: 50 },
    );
    const snap = await page.evaluate(() => (window as any).__emss.snapshot());
    await page.keyboard.up('ArrowUp');
    const history = await page.evaluate(() => (window as any).__emss.history() as string);
    console.log(`stopped at x ${snap.pose.x_mm.toFixed(0)} mm, mode ${snap.mode}, e-stop ${snap.emergency_stop}\n${history}`);
    expect(Math.abs(snap.wheels.left_mm_s) + Math.abs(snap.wheels.right_mm_s)).toBeLessThan(1);
    expect(history).toMatch(/COLLISION|IR|obstacle|bump/i);
    await onlyHeat(app);
    const px = await app.canvasPixels('[data-viewport="1"] canvas');
    const r = count(px, red);
    console.log(`red heat pixels: ${r}`);
    expect(r).toBeGreaterThan(30);
    await app.screenshot('interface-wall');
    expect(app.errors).toEqual([]);
  });

  it('the E-STOP button stops a moving robot', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    await noRamp(app);
    await page.locator('[data-viewport="1"] canvas').click();
    await page.keyboard.down('ArrowUp');
    await until(page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 50);
    await coreTime(page, 300); // moving for a while
    await page.click('#estop'); // the key is still held: the stop must win anyway
    await until(page, () => (window as any).__emss.snapshot()?.emergency_stop === true);
    await robotStopped(page);
    const a = await page.evaluate(() => (window as any).__emss.truth());
    await coreTime(page, 500); // the assertion: half a second of the robot's time with the key held, no motion
    const b = await page.evaluate(() => (window as any).__emss.truth());
    const snap = await page.evaluate(() => (window as any).__emss.snapshot());
    await page.keyboard.up('ArrowUp');
    expect(dist(a, b)).toBeLessThan(2);
    expect(snap.emergency_stop).toBe(true);
    expect(await page.textContent('#safety-banner')).toMatch(/[Ee]mergency stop/);
    await app.screenshot('interface-estop');
    expect(app.errors).toEqual([]);
  });

  it('the watchdog stops the robot when frames stop, says why, and driving resumes only on the user\'s action', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    await noRamp(app);
    await page.locator('[data-viewport="1"] canvas').click();
    await page.keyboard.down('ArrowUp');
    await until(page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100);
    await page.evaluate(() => (window as any).__emss.mute(600)); // the robot falls silent for 0.6 s
    await until(page, () => (window as any).__emss.snapshot()?.watchdog.tripped === true);
    await until(page, () => /[Ww]atchdog/.test(document.querySelector('#safety-banner')?.textContent ?? ''));
    await coreTime(page, 300); // frames flow again (the Core counts them); the key is still held
    await robotStopped(page);
    const a = await page.evaluate(() => (window as any).__emss.truth());
    await coreTime(page, 400); // the assertion: 0.4 s of the robot's time with frames flowing, no motion
    const b = await page.evaluate(() => (window as any).__emss.truth());
    expect(dist(a, b)).toBeLessThan(2); // not resumed by itself
    await app.screenshot('interface-watchdog');
    await page.click('#release-estop');
    await page.locator('[data-viewport="1"] canvas').click();
    const c = await poll(() => page.evaluate(() => (window as any).__emss.truth()), (p) => dist(b, p) > 50, WAIT_MS, 'the robot to drive again');
    await page.keyboard.up('ArrowUp');
    expect(dist(b, c)).toBeGreaterThan(50); // the user's release lets it drive again
    expect(app.errors).toEqual([]);
  });

  it('a hung core worker: the page stops the robot itself and says so', async () => {
    // The core worker's module gets a test-only handler that blocks its thread for 5 s.
    const hang = `self.addEventListener('message', (e) => { if (e.data && e.data.type === 'test-hang') { const t = Date.now(); while (Date.now() - t < 5000) {} } });\n`;
    app = await openApp('#/interface?map=aws_small_house', {
      beforeGoto: (page) =>
        page.route('**/src/runtime/core-worker.ts*', async (route) => {
          const res = await route.fetch();
          await route.fulfill({ response: res, body: hang + (await res.text()) });
        }),
    });
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    await noRamp(app);
    await page.locator('[data-viewport="1"] canvas').click();
    await page.keyboard.down('ArrowUp');
    await page.waitForFunction(() => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100, undefined, { timeout: 30_000 });
    const t0 = await page.evaluate(() => performance.now());
    await page.evaluate(() => (window as any).__emss.sendRaw({ type: 'test-hang' }));
    await page.waitForFunction(() => /stopped responding/.test(document.querySelector('#link-status')?.textContent ?? ''), undefined, { timeout: 30_000 });
    const t1 = await page.evaluate(() => performance.now());
    console.log(`hung core worker: the page stopped the robot itself ${Math.round(t1 - t0)} ms after the hang began`);
    expect(await page.textContent('#link-status')).toMatch(/robot was sent a stop from the page/);
    await page.keyboard.up('ArrowUp');
    expect(await page.isEnabled('#connect')).toBe(true);
    await app.screenshot('interface-core-hung');
    // Connect works again with the fresh core worker.
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss.link() === 'connected', undefined, { timeout: 30_000 });
    expect(app.errors).toEqual([]);
  });

  it('a pulled cable shows its message, and Connect works again', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    await page.evaluate(() => (window as any).__emss.unplug());
    await page.waitForFunction(() => (window as any).__emss.link() === 'disconnected', undefined, { timeout: 30_000 });
    expect(await page.textContent('#link-status')).toMatch(/disconnected/i);
    expect(await page.isEnabled('#connect')).toBe(true);
    await app.screenshot('interface-disconnected');
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss.link() === 'connected', undefined, { timeout: 30_000 });
    expect(app.errors).toEqual([]);
  });

  it('the on-screen joystick drives on a drag and springs back on release', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    await noRamp(app);
    const box = (await page.locator('.joystick').boundingBox())!;
    const cx = box.x + box.width / 2;
    const cy = box.y + box.height / 2;
    const start = await page.evaluate(() => (window as any).__emss.truth());
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx, cy - box.height, { steps: 5 }); // full forward (clamped to the rim)
    await until(page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100);
    await coreTime(page, 300); // at speed for a while
    const during = await page.evaluate(() => (window as any).__emss.snapshot().wheels);
    await page.mouse.up();
    await robotStopped(page);
    const after = await page.evaluate(() => (window as any).__emss.snapshot().wheels);
    const end = await page.evaluate(() => (window as any).__emss.truth());
    expect(during.left_mm_s).toBeGreaterThan(100);
    expect(during.left_mm_s).toBeCloseTo(during.right_mm_s, 0); // straight up: no turn
    expect(Math.abs(after.left_mm_s)).toBeLessThan(1); // spring back to centre
    expect(Math.abs(after.right_mm_s)).toBeLessThan(1);
    expect(end.x_mm - start.x_mm).toBeGreaterThan(100);
    expect(app.errors).toEqual([]);
  });

  it('a gamepad drives with its left stick and its button 1 is an emergency stop', async () => {
    app = await openApp('#/interface?map=aws_small_house', {
      initScript: () => {
        const pad = { id: 'fake pad', index: 0, connected: true, axes: [0, 0, 0, 0], buttons: Array.from({ length: 16 }, () => ({ pressed: false, value: 0 })) };
        (window as any).__pad = pad;
        Object.defineProperty(Navigator.prototype, 'getGamepads', { value: () => [pad], configurable: true });
      },
    });
    const { page } = app;
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    await noRamp(app);
    await page.evaluate(() => ((window as any).__pad.axes[1] = -1)); // stick pushed up
    await page.waitForFunction(() => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100, undefined, { timeout: 30_000 });
    await page.evaluate(() => ((window as any).__pad.buttons[1] = { pressed: true, value: 1 }));
    await until(page, () => (window as any).__emss.snapshot()?.emergency_stop === true);
    await robotStopped(page);
    const a = await page.evaluate(() => (window as any).__emss.truth());
    await coreTime(page, 400); // the assertion: 0.4 s of the robot's time, stick still pushed, no motion
    const b = await page.evaluate(() => (window as any).__emss.truth());
    expect(dist(a, b)).toBeLessThan(2); // stick still pushed: the stop holds
    expect(app.errors).toEqual([]);
  });

  it('the viewport zooms with the wheel around the cursor and pans by dragging', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page } = app;
    const canvas = page.locator('[data-viewport="1"] canvas');
    const box = (await canvas.boundingBox())!;
    const cam = () => page.evaluate(() => ({ ...(window as any).__emss.viewports()[0].camera }));
    const sx = box.width * 0.3;
    const sy = box.height * 0.4;
    const before = await cam();
    const under = [(sx - before.width_px / 2) / before.px_per_mm + before.cx_mm, (sy - before.height_px / 2) / before.px_per_mm + before.cy_mm];
    await page.mouse.move(box.x + sx, box.y + sy);
    await page.mouse.wheel(0, -300); // zoom in ×1.2³
    await until(page, (z) => (window as any).__emss.viewports()[0].camera.px_per_mm > z * 1.7, before.px_per_mm);
    const zoomed = await cam();
    expect(zoomed.px_per_mm / before.px_per_mm).toBeCloseTo(1.728, 2);
    const still = [(under[0]! - zoomed.cx_mm) * zoomed.px_per_mm + zoomed.width_px / 2, (under[1]! - zoomed.cy_mm) * zoomed.px_per_mm + zoomed.height_px / 2];
    // The pointer lands on whole CSS pixels while the canvas box may sit at a fraction: allow 1.5 px.
    expect(Math.abs(still[0]! - sx)).toBeLessThan(1.5);
    expect(Math.abs(still[1]! - sy)).toBeLessThan(1.5);
    await page.mouse.down();
    await page.mouse.move(box.x + sx + 100, box.y + sy + 40, { steps: 4 });
    await page.mouse.up();
    const panned = await cam();
    expect((zoomed.cx_mm - panned.cx_mm) * zoomed.px_per_mm).toBeCloseTo(100, 0);
    expect((zoomed.cy_mm - panned.cy_mm) * zoomed.px_per_mm).toBeCloseTo(40, 0);
    expect(await page.isChecked('[data-viewport="1"] .viewport-toolbar label:has-text("Follow") input')).toBe(false);
    await page.click('[data-viewport="1"] button:has-text("Find Robot")');
    const found = await cam();
    const truth = await page.evaluate(() => (window as any).__emss.snapshot().pose);
    expect(found.cx_mm).toBeCloseTo(truth.x_mm, -1);
    expect(found.cy_mm).toBeCloseTo(truth.y_mm, -1);
    expect(app.errors).toEqual([]);
  });

  it('several viewports, one popped out into its own window that draws the same floor', async () => {
    app = await openConnected('#/interface?map=aws_small_house', { truth: true });
    const { page, context } = app;
    await page.click('#add-viewport');
    expect(await page.locator('.viewport').count()).toBe(2);
    const [popup] = await Promise.all([context.waitForEvent('page'), page.click('[data-viewport="1"] button:has-text("Pop out")')]);
    await popup.waitForSelector('.viewport canvas');
    // The popped viewport paints the floor plan: light wall pixels on the dark floor (on its own animation frames).
    const lightPixels = (): Promise<number> =>
      popup.$eval('.viewport canvas', (el) => {
        const c = el as HTMLCanvasElement;
        const d = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4) if (d[i]! > 150 && d[i + 1]! > 150 && d[i + 2]! > 150) n++;
        return n;
      });
    const light = await poll(lightPixels, (n) => n > 1000, WAIT_MS, 'the popped viewport to draw the floor');
    expect(light).toBeGreaterThan(1000);
    await popup.screenshot({ path: new URL('../../artifacts/e2e/interface-popout.png', import.meta.url).pathname });
    expect(app.errors).toEqual([]);
  });

  it('an own PNG with its scale: the emulator runs on it from its most open spot', async () => {
    app = await openApp('#/interface?autoconnect=0');
    const { page } = app;
    const png = new URL('../../public/maps/aws_small_house.png', import.meta.url).pathname;
    await page.setInputFiles('input[aria-label="Own map PNG"]', png);
    await page.fill('input[aria-label="Own map mm per pixel"]', '50');
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected' && !!(window as any).__emss.truth(), undefined, { timeout: 30_000 });
    const truth = await page.evaluate(() => (window as any).__emss.truth());
    const history = await page.evaluate(() => (window as any).__emss.history() as string);
    expect(history).toContain('Emulator on aws_small_house.png (376×224 px at 50 mm/px)');
    // Inside the 18.8 m × 11.2 m plan and not at its (walled) edge.
    expect(truth.x_mm).toBeGreaterThan(500);
    expect(truth.x_mm).toBeLessThan(18_300);
    expect(truth.y_mm).toBeGreaterThan(500);
    expect(truth.y_mm).toBeLessThan(10_700);
    expect(app.errors).toEqual([]);
  });

  it('without WebSerial, choosing the Create names the browsers that have it', async () => {
    app = await openApp('#/interface?autoconnect=0', {
      initScript: () => Object.defineProperty(Navigator.prototype, 'serial', { get: () => undefined, configurable: true }),
    });
    const { page } = app;
    await page.selectOption('select[aria-label="Transport"]', 'serial');
    await page.click('#connect');
    await page.waitForFunction(() => document.querySelector('#link-status')?.getAttribute('data-state') === 'error');
    expect(await page.textContent('#link-status')).toMatch(/Chromium.*Chrome.*Edge/);
    expect(await page.isEnabled('#connect')).toBe(true);
    await app.screenshot('interface-no-webserial');
    expect(app.errors).toEqual([]);
  });
});
