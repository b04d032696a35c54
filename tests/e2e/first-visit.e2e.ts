// A newcomer's first minute, in a real Chromium with a fresh profile: the first-visit overlay points at
// Connect, the emulator, the joystick, the E-STOP and the Present button; the E-STOP button and keys
// work while it is shown; `?` lists the keyboard shortcuts; once dismissed it does not come back.
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

const estopped = (): boolean => (window as any).__emss.snapshot()?.emergency_stop === true;
const released = (): boolean => (window as any).__emss.snapshot()?.emergency_stop === false;

describe('the first visit', () => {
  it('points at the five things, never blocks the E-STOP, and is not shown again once dismissed', async () => {
    app = await openApp('#/interface', { firstVisit: true });
    const { page } = app;
    await page.waitForSelector('#first-visit', { state: 'visible' });
    const text = await page.locator('#first-visit').innerText();
    for (const what of ['The emulator', 'Connect', 'The joystick', 'E-STOP', 'Present']) expect(text).toContain(what);
    await until(page, () => (window as any).__emss?.link() === 'connected');
    await until(page, () => !!(window as any).__emss.snapshot());
    // Each ring is around its target (the list's order): the E-STOP's is the fourth.
    const targets = ['select[aria-label="Transport"]', '#connect', '.joystick', '#estop', '#open-present'];
    const rings = page.locator('.first-visit-ring');
    expect(await rings.count()).toBe(5);
    for (const [i, sel] of targets.entries()) {
      const t = (await page.locator(sel).first().boundingBox())!;
      const r = (await rings.nth(i).boundingBox())!;
      expect(r.x).toBeLessThanOrEqual(t.x);
      expect(r.y).toBeLessThanOrEqual(t.y);
      expect(r.x + r.width).toBeGreaterThanOrEqual(t.x + t.width);
      expect(r.y + r.height).toBeGreaterThanOrEqual(t.y + t.height);
    }
    // The E-STOP button takes the click (Playwright refuses to click an element something covers).
    await page.click('#estop');
    await until(page, estopped);
    await page.click('#release-estop');
    await until(page, released);
    // …and the keys, too.
    await page.keyboard.press('Space');
    await until(page, estopped);
    await page.click('#release-estop');
    await until(page, released);
    await page.keyboard.press('Escape');
    await until(page, estopped);
    await page.click('#release-estop');
    await until(page, released);
    expect(await page.locator('#first-visit').isVisible()).toBe(true); // still there: no key dismissed it
    // `?` shows the shortcuts and hides them again.
    await page.keyboard.press('?');
    await page.waitForSelector('#shortcut-help', { state: 'visible' });
    expect(await page.locator('#shortcut-help').innerText()).toMatch(/Space, Esc[\s\S]*E-STOP/);
    await page.keyboard.press('?');
    await page.waitForSelector('#shortcut-help', { state: 'hidden' });
    await app.screenshot('first-visit');
    // Another page of the app: the overlay goes with the Interface, and comes back with it.
    await page.click('nav a[data-route="/spline-lab"]');
    await page.waitForSelector('#first-visit', { state: 'hidden' });
    await page.click('nav a[data-route="/interface"]');
    await page.waitForSelector('#first-visit', { state: 'visible' });
    await page.click('#first-visit-dismiss');
    await page.waitForSelector('#first-visit', { state: 'detached' });
    await page.reload({ waitUntil: 'load' });
    await until(page, () => (window as any).__emss?.link() === 'connected');
    expect(await page.locator('#first-visit').count()).toBe(0);
    // `?` still works for a returning user.
    await page.keyboard.press('?');
    await page.waitForSelector('#shortcut-help', { state: 'visible' });
    expect(app.errors).toEqual([]);
  });
});
