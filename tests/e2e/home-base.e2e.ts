// Issue 11 in a real Chromium against the emulated Create: the map's Home Base is drawn and known to
// the robot; the Place Home Base tool (press, drag to point the beams) moves the emulator's base and sets
// home_base.pose, and a spot whose contacts are in a wall is refused with the emulator's message; the
// emulator starts with the battery the user chose (a bad value named), the gauge shows it with the
// low-battery warning; Dock now without a known base says so; and, once the engine has its Dock task,
// Dock now drives the robot onto the base, where the charge rises.
import { readFileSync } from 'node:fs';
import { afterEach, describe, expect, it } from 'vitest';
import { hexRgb, colourNear, openApp, type AppPage } from './support/browser';
import { type Pose } from './support/app';
import { WAIT_MS, coreTime, frames, poll, until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

const MAP = 'turtlebot3_world';
const index = JSON.parse(readFileSync(new URL('../../public/maps/index.json', import.meta.url), 'utf8')) as {
  maps: { name: string; dock_x_mm: number; dock_y_mm: number; dock_heading_deg: number }[];
};
const entry = index.maps.find((m) => m.name === MAP)!;
const MAP_DOCK: Pose = { x_mm: entry.dock_x_mm, y_mm: entry.dock_y_mm, heading_deg: entry.dock_heading_deg };
// Colours of the drawing (web/src/ui/interface/viewport/layers.ts BASE_COLOURS).
const EMITTER = hexRgb('#ffd166');
const KNOWN = hexRgb('#c77dff');

async function ready(a: AppPage, connected: boolean): Promise<void> {
  await a.page.waitForFunction(() => (window as any).__emssEditors?.ready(), undefined, { timeout: WAIT_MS });
  if (!connected) return;
  await a.page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: WAIT_MS });
  await a.page.waitForFunction(() => !!(window as any).__emss.snapshot()?.pose && !!(window as any).__emss.truth(), undefined, { timeout: WAIT_MS });
}

/** Canvas pixel coordinates of a floor point in viewport 1 (deviceScaleFactor 1). */
async function canvasOf(a: AppPage, x_mm: number, y_mm: number): Promise<[number, number]> {
  return a.page.evaluate(
    ([x, y]) => {
      const c = (window as any).__emss.viewports()[0].camera;
      return [(x - c.cx_mm) * c.px_per_mm + c.width_px / 2, (y - c.cy_mm) * c.px_per_mm + c.height_px / 2] as [number, number];
    },
    [x_mm, y_mm],
  );
}

async function pageOf(a: AppPage, x_mm: number, y_mm: number): Promise<[number, number]> {
  const [cx, cy] = await canvasOf(a, x_mm, y_mm);
  const r = await a.page.evaluate(() => {
    const b = (window as any).__emss.viewports()[0].canvas.getBoundingClientRect();
    return [b.left, b.top] as [number, number];
  });
  return [r[0] + cx, r[1] + cy];
}

const emulatorBase = (a: AppPage): Promise<Pose | null> => a.page.evaluate(() => (window as any).__emss.emulatorBase());
const knownBase = (a: AppPage): Promise<Pose | null> => a.page.evaluate(() => (window as any).__emss.snapshot()?.home_base ?? null);
const setting = (a: AppPage): Promise<string> => a.page.evaluate(() => String((window as any).__emssEditors.setting('home_base.pose')));
const near = (p: Pose | null, q: Pose, mm: number): boolean =>
  !!p && Math.hypot(p.x_mm - q.x_mm, p.y_mm - q.y_mm) <= mm && Math.abs(p.heading_deg - q.heading_deg) < 0.5;

describe('Home Base and battery on the Interface', () => {
  it('the map’s base is drawn and known; Place Home Base by press-and-drag moves the emulator’s base and sets home_base.pose; a bad spot is refused', async () => {
    app = await openApp(`#/interface?map=${MAP}`);
    await ready(app, true);
    const { page } = app;
    // The emulator starts with the map's base, and the robot (home_base.pose empty) is told it.
    await poll(() => emulatorBase(app!), (b) => near(b, MAP_DOCK, 0.5), WAIT_MS, "the emulator's base at the map's dock");
    await poll(() => knownBase(app!), (b) => near(b, MAP_DOCK, 0.5), WAIT_MS, "the Core's known base");
    expect(await setting(app)).toBe('');
    const vp = page.locator('[data-viewport="1"]');
    await vp.locator('label', { hasText: 'Follow' }).locator('input').uncheck(); // the camera holds still for the clicks
    await frames(page, 3);
    let px = await app.canvasPixels('[data-viewport="1"] canvas');
    const [ex, ey] = await canvasOf(app, MAP_DOCK.x_mm, MAP_DOCK.y_mm);
    expect(colourNear(px, ex, ey, EMITTER, 4), 'the emitter on the Physical layer').toBe(true);
    expect(colourNear(px, ex, ey, KNOWN, 3), "the robot's known base").toBe(true);

    // Place: press at (2425, 1000) and drag 1 m down the screen: beams at −90°, contacts at y 1200.
    await vp.locator('button[data-tool="base"]').click();
    await expect.poll(() => vp.locator('[data-tool-field="base-heading"]').isVisible()).toBe(true);
    const want: Pose = { x_mm: 2425, y_mm: 1000, heading_deg: -90 };
    const mmPerPx = await page.evaluate(() => 1 / (window as any).__emss.viewports()[0].camera.px_per_mm);
    const [sx, sy] = await pageOf(app, want.x_mm, want.y_mm);
    const [tx, ty] = await pageOf(app, want.x_mm, want.y_mm + 1000);
    await page.mouse.move(sx, sy);
    await page.mouse.down();
    await page.mouse.move(tx, ty, { steps: 5 });
    await page.mouse.up();
    const placed = await poll(() => emulatorBase(app!), (b) => near(b, want, 1.5 * mmPerPx), WAIT_MS, "the emulator's base moved");
    await poll(() => setting(app!), (t) => t === `${placed!.x_mm},${placed!.y_mm},-90`, WAIT_MS, 'home_base.pose set');
    await poll(() => knownBase(app!), (b) => near(b, placed!, 0.5), WAIT_MS, 'the running Core has the new base');
    await expect.poll(() => vp.locator('[data-readout="env"]').textContent()).toContain('home_base.pose');
    await expect.poll(() => page.locator('#home-base-known').textContent()).toContain(`x ${placed!.x_mm} mm`);
    // The Settings Editor shows the pose in its text field, with the allowed form beside it.
    const field = page.locator('input[data-setting="home_base.pose"]');
    expect(await field.inputValue()).toBe(`${placed!.x_mm},${placed!.y_mm},-90`);
    expect(await page.locator('.ed-setting[data-key="home_base.pose"] .ed-hint').textContent()).toContain('x_mm,y_mm,heading_deg');
    await frames(page, 3);
    px = await app.canvasPixels('[data-viewport="1"] canvas');
    const [nx, ny] = await canvasOf(app, placed!.x_mm, placed!.y_mm);
    expect(colourNear(px, nx, ny, EMITTER, 4), 'the moved emitter is drawn').toBe(true);
    expect(colourNear(px, ex, ey, EMITTER, 2), 'nothing left at the old place').toBe(false);
    await app.screenshot('home-base-placed');

    // A click facing the top wall (heading field 90°): the contacts would be off the floor: refused.
    await vp.locator('[data-tool-field="base-heading"]').fill('90');
    const [bx, by] = await pageOf(app, MAP_DOCK.x_mm, MAP_DOCK.y_mm);
    await page.mouse.click(bx, by);
    await expect.poll(() => vp.locator('[data-readout="env"]').textContent(), { timeout: WAIT_MS }).toContain('was not placed');
    expect(await vp.locator('[data-readout="env"]').textContent()).toContain('into a wall');
    expect(near(await emulatorBase(app), placed!, 0.5)).toBe(true);
    expect(await setting(app)).toBe(`${placed!.x_mm},${placed!.y_mm},-90`);
    expect(app.errors).toEqual([]);
  });

  it('the emulator starts with the chosen battery: a bad value is named, a low one shows in the gauge with the warning; Dock now without a base says why', async () => {
    app = await openApp(`#/interface?autoconnect=0`);
    await ready(app, false);
    const { page } = app;
    await page.selectOption('select[aria-label="Map"]', MAP);
    await page.fill('#emulator-charge', '3500');
    await page.locator('#emulator-charge').dispatchEvent('change');
    await page.click('#connect');
    await expect.poll(() => page.locator('#link-status').textContent(), { timeout: WAIT_MS }).toContain('3500 mAh is outside 0–3000 mAh');
    expect(await page.evaluate(() => (window as any).__emss.link())).not.toBe('connected');

    await page.fill('#emulator-charge', '450');
    await page.locator('#emulator-charge').dispatchEvent('change');
    await page.click('#connect');
    await ready(app, true);
    await until(page, () => !!(window as any).__emss.snapshot()?.battery);
    const b = await page.evaluate(() => (window as any).__emss.snapshot().battery);
    expect(b.capacity_mah).toBe(3000);
    expect(b.charge_mah).toBeGreaterThan(440);
    expect(b.charge_mah).toBeLessThanOrEqual(450);
    const state = await page.evaluate(() => (window as any).__emss.emulatorState());
    expect(state.battery_charge_mah).toBeLessThanOrEqual(450);
    // The gauge: % and mAh with units, the bar amber (below battery.warn_percent, 25 %), the warning.
    const pct = Number((await page.locator('#battery-percent').textContent())!.replace(' %', ''));
    expect(pct).toBeGreaterThan(14.5);
    expect(pct).toBeLessThanOrEqual(15);
    await expect.poll(() => page.locator('#battery-charge').textContent()).toMatch(/^4\d\d of 3000 mAh$/);
    expect(await page.locator('#battery-electrical').textContent()).toMatch(/V · -\d+ mA \(discharging\) · (\d+ °C|— °C \(not streamed\))/);
    expect(await page.locator('#battery-time').textContent()).toMatch(/Time left at this draw: (\d+ h \d\d min|\d+ min)/);
    expect(await page.locator('#battery-consumption').textContent()).toContain('mAh/m');
    expect(await page.locator('#battery-bar').getAttribute('data-level')).toBe('low');
    await expect.poll(() => page.locator('#battery-warning').isVisible()).toBe(true);
    expect(await page.locator('#battery-warning').textContent()).toContain('battery low');
    // …and beside the E-STOP, where it is seen without scrolling.
    expect(await page.locator('#battery-banner').isVisible()).toBe(true);
    expect(await page.locator('#battery-banner').textContent()).toContain('battery low');
    await page.locator('#battery-panel').scrollIntoViewIfNeeded();
    await expect.poll(() => page.evaluate(() => (window as any).__emss.history() as string)).toContain('battery low');
    await app.screenshot('battery-low');

    // No base at all (removed from the emulator and home_base.pose cleared): Dock now names what is missing.
    const vp = page.locator('[data-viewport="1"]');
    await vp.locator('button[data-tool="base"]').click();
    await vp.locator('button[data-tool="remove-base"]').click();
    await poll(() => emulatorBase(app!), (x) => x === null, WAIT_MS, "the emulator's base removed");
    await poll(() => knownBase(app!), (x) => x === null, WAIT_MS, 'the Core knows no base');
    await expect.poll(() => page.locator('#home-base-known').textContent()).toContain('No Home Base known');
    await page.click('#dock-now');
    await expect.poll(() => page.locator('#dock-now-status').textContent(), { timeout: WAIT_MS }).toContain('Dock now was refused');
    expect(await page.locator('#dock-now-status').textContent()).toContain('no Home Base known');
    expect(await page.locator('#dock-now-status').getAttribute('data-error')).toBe('true');
    expect(app.errors).toEqual([]);
  });

  it('Dock now on a low battery: the robot drives onto its base and the gauge’s charge rises while it charges', async (ctx) => {
    app = await openApp(`#/interface?autoconnect=0`);
    await ready(app, false);
    const { page } = app;
    const tasks = await page.locator('#task-kind option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
    // The engine's Dock task (issue 11) lands in the task registry separately; until it does, this is skipped.
    if (!tasks.includes('dock')) ctx.skip('the engine has no "dock" task in its registry yet (issue 11 engine work)');
    await page.selectOption('select[aria-label="Map"]', MAP);
    await page.fill('#emulator-charge', '300');
    await page.locator('#emulator-charge').dispatchEvent('change');
    await page.click('#connect');
    await ready(app, true);
    await poll(() => knownBase(app!), (b) => near(b, MAP_DOCK, 0.5), WAIT_MS, "the Core's known base");
    await until(page, () => !!(window as any).__emss.snapshot()?.battery);
    await page.click('#dock-now');
    await expect.poll(() => page.locator('#dock-now-status').textContent(), { timeout: WAIT_MS }).toContain('Dock now sent');
    await expect.poll(() => page.locator('#dock-status').textContent(), { timeout: WAIT_MS }).toContain('Dock (task');
    // On the contacts: the emulator says docked, the Core's battery view says on the Home Base.
    await poll(() => page.evaluate(() => (window as any).__emss.emulatorState()?.docked === true), (v) => v, 180_000, 'the emulator docked');
    await poll(() => page.evaluate(() => (window as any).__emss.snapshot()?.battery?.on_home_base === true), (v) => v, WAIT_MS, 'on_home_base');
    await expect.poll(() => page.locator('#battery-state').textContent(), { timeout: WAIT_MS }).toContain('on the Home Base');
    const charge0 = await page.evaluate(() => (window as any).__emss.snapshot().battery.charge_mah as number);
    // 1.5 A fast charge: 5 s of the robot's time adds about 2 mAh.
    await coreTime(page, 5000);
    await poll(() => page.evaluate(() => (window as any).__emss.snapshot().battery.charge_mah as number), (c) => c > charge0 + 1, WAIT_MS, 'the charge rising');
    await expect.poll(() => page.locator('#battery-bar').getAttribute('data-level')).toBe('charging');
    await expect.poll(() => page.locator('#battery-electrical').textContent()).toContain('(charging)');
    await expect.poll(() => page.locator('#battery-time').textContent()).toContain('Full in');
    await app.screenshot('battery-docked-charging');
    expect(app.errors).toEqual([]);
  }, 300_000);

  it('a mission queued from the Task Editor on a low battery goes home first: the gauge shows its phase, it docks and charges', async (ctx) => {
    app = await openApp(`#/interface?autoconnect=0`);
    await ready(app, false);
    const { page } = app;
    const tasks = await page.locator('#task-kind option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
    if (!tasks.includes('mission')) ctx.skip('the engine has no "mission" task in its registry yet (issue 11 engine work)');
    await page.selectOption('select[aria-label="Map"]', MAP);
    await page.fill('#emulator-charge', '8');
    await page.selectOption('#emulator-charge-unit', '%');
    await page.fill('#emulator-charge', '8');
    await page.locator('#emulator-charge').dispatchEvent('change');
    await page.click('#connect');
    await ready(app, true);
    await until(page, () => !!(window as any).__emss.snapshot()?.battery);
    expect(await page.evaluate(() => (window as any).__emss.snapshot().battery.charge_mah as number)).toBeLessThanOrEqual(240);
    await page.selectOption('#task-kind', 'mission');
    await page.click('#task-add');
    await expect.poll(() => page.locator('#mission-status').textContent(), { timeout: WAIT_MS }).toMatch(/^Mission \(task \d+\): \w+ · \d+ charge cycles?/);
    // 8 % is below the reserve plus the way home: the mission turns home before it explores.
    await poll(() => page.evaluate(() => (window as any).__emss.emulatorState()?.docked === true), (v) => v, 180_000, 'the emulator docked');
    await expect.poll(() => page.locator('#mission-status').textContent(), { timeout: 60_000 }).toContain('charging');
    const charge0 = await page.evaluate(() => (window as any).__emss.snapshot().battery.charge_mah as number);
    await poll(() => page.evaluate(() => (window as any).__emss.snapshot().battery.charge_mah as number), (c) => c > charge0 + 1, WAIT_MS, 'the charge rising');
    await expect.poll(() => page.locator('#battery-bar').getAttribute('data-level')).toBe('charging');
    await app.screenshot('mission-charging');
    expect(app.errors).toEqual([]);
  }, 300_000);
});
