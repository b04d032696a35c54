// The Present view and the pop-outs are fed by the core worker (runtime/view-feed.ts), not by the
// Interface window's animation frame: with the Interface hidden — its animation frames stopped, its
// document reporting `hidden`, as a background tab's — the Present tab and a popped-out viewport keep
// drawing at their display's rate, get a new frame from the feed for nearly every frame they draw, and
// show the robot turning (a Test Move spinning on the spot, not the joystick: hiding the page lets go of
// a manual yoke, the safety behaviour this test leaves alone). Headless Chromium keeps every tab
// visible — a background tab, or its window minimised through CDP (`Browser.setWindowBounds`), still
// gets its animation frames there (checked) — so the test does to the Interface what hiding does.
import { afterEach, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import type { AppPage } from './support/browser';
import { openConnected } from './support/app';
import { until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/** A Test Move (a spin on the spot: nothing to bump into), queued and started from the Task Editor like
 * a user would; returns once the wheels turn. */
async function startTask(page: Page): Promise<void> {
  await page.waitForSelector('#task-editor');
  await page.selectOption('#task-kind', 'test-move');
  await page.selectOption('[aria-label="test-move pattern"]', 'rotate360');
  await page.click('#task-add');
  await until(page, () => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'test-move' && t.state === 'Running'));
  await until(page, () => {
    const w = (window as any).__emss.snapshot()?.wheels;
    return w && (w.left_mm_s !== 0 || w.right_mm_s !== 0);
  });
}

/**
 * The Interface as a background tab shows it: `visibilityState` hidden (and its event, so every
 * hidden-tab path of the page runs) and no more animation frames for it — its frame loop ends.
 */
async function hideInterface(page: Page): Promise<void> {
  await page.evaluate(() => {
    Object.defineProperty(document, 'visibilityState', { value: 'hidden', configurable: true });
    Object.defineProperty(document, 'hidden', { value: true, configurable: true });
    document.dispatchEvent(new Event('visibilitychange'));
    window.requestAnimationFrame = () => 0;
  });
}

interface Rate {
  /** Animation frames the page's display gave over the span. */
  display: number;
  drawn: number;
  received: number;
  moved_mm: number;
  turned_deg: number;
  span_ms: number;
}

/** Over `ms` of the view page's own clock: its display's frames, the frames the view drew and received,
 * and how far the pose it shows moved. `hook` names the page's test handle. */
async function measure(view: Page, hook: '__emssPresent' | '__emssView', ms: number): Promise<Rate> {
  return view.evaluate(
    ([name, span]) =>
      new Promise<Rate>((resolve) => {
        const h = (window as any)[name];
        const d0 = h.drawn();
        const r0 = h.received();
        const p0 = h.pose();
        const t0 = performance.now();
        let display = 0;
        const step = (): void => {
          display += 1;
          const t = performance.now() - t0;
          if (t < span) return void requestAnimationFrame(step);
          const p1 = h.pose();
          resolve({ display, drawn: h.drawn() - d0, received: h.received() - r0, moved_mm: p0 && p1 ? Math.hypot(p1.x_mm - p0.x_mm, p1.y_mm - p0.y_mm) : 0, turned_deg: p0 && p1 ? Math.abs(((p1.heading_deg - p0.heading_deg + 540) % 360) - 180) : 0, span_ms: t });
        };
        requestAnimationFrame(step);
      }),
    [hook, ms] as const,
  );
}

describe('views fed by the core worker', () => {
  it('the Present view keeps drawing the turning robot while the Interface is hidden', async () => {
    app = await openConnected('#/interface', { editors: true });
    const { page, context } = app;
    const [present] = await Promise.all([context.waitForEvent('page'), page.click('#open-present')]);
    await present.waitForLoadState('load');
    await until(present, () => (window as any).__emssPresent?.live() && !!(window as any).__emssPresent.pose());
    // No controls in the view: not one button, input, select or link on the page.
    expect(await present.locator('button, input, select, textarea, a[href]:visible').count()).toBe(0);
    expect(await present.locator('#view-only').innerText()).toContain('VIEW ONLY');
    await until(present, () => (window as any).__emssPresent.plan() !== null); // the Physical layer's map came through the feed
    await startTask(page);
    await hideInterface(page);
    const hiddenAt = await page.evaluate(() => (window as any).__emss.pageFrames());
    const r = await measure(present, '__emssPresent', 3000);
    const hiddenFrames = (await page.evaluate(() => (window as any).__emss.pageFrames())) - hiddenAt;
    console.log(`present view, Interface hidden: ${JSON.stringify(r)}; Interface frames meanwhile ${hiddenFrames}`);
    expect(hiddenFrames).toBeLessThanOrEqual(1); // the Interface really drew nothing (one frame may be under way)
    expect(r.drawn).toBeGreaterThanOrEqual(r.display - 2); // a frame for every frame of its display
    expect(r.received).toBeGreaterThanOrEqual(0.8 * r.drawn); // nearly each with a fresh frame from the core worker
    expect(r.turned_deg).toBeGreaterThan(5); // and the robot turns in it
    const figures = await present.locator('.present-figures').innerText();
    expect(figures).toMatch(/Battery\s+\d+ %/i);
    expect(figures).toMatch(/\d+ mm\/s/);
    expect(figures).toContain('test-move');
    expect(figures).toMatch(/\d+(\.\d)? m²/);
    expect(figures).toMatch(/\d+:\d\d/);
    await present.screenshot({ path: 'artifacts/e2e/present-view.png' });
    // The wheel zooms (the one adjustment a presenter has): wheel down shows more floor.
    const span0 = await present.evaluate(() => (window as any).__emssPresent.span_mm());
    await present.mouse.move(300, 300);
    await present.mouse.wheel(0, 300);
    await until(present, (s) => (window as any).__emssPresent.span_mm() > s * 1.5, span0);
    // No button, but Space in the Present tab stops the robot as in every window that shows it.
    const before = await present.evaluate(() => (window as any).__emssPresent.coreFrames());
    await present.keyboard.press('Space');
    await until(present, () => (window as any).__emssPresent.estopped());
    const after = await present.evaluate(() => (window as any).__emssPresent.coreFrames());
    console.log(`Space in the Present tab → E-STOP seen in the view after ${after - before} core frames (${(after - before) * 15} ms of the robot's time, feed round trip included)`);
    expect(app.errors).toEqual([]);
  });

  it('a popped-out viewport keeps drawing the turning robot while the Interface is hidden', async () => {
    app = await openConnected('#/interface', { editors: true });
    const { page, context } = app;
    const [popout] = await Promise.all([context.waitForEvent('page'), page.locator('[data-viewport="1"] button:has-text("Pop out")').click()]);
    await until(popout, () => !!(window as any).__emssView?.pose());
    await startTask(page);
    await hideInterface(page);
    const r = await measure(popout, '__emssView', 3000);
    console.log(`pop-out, Interface hidden: ${JSON.stringify(r)}`);
    expect(r.drawn).toBeGreaterThanOrEqual(r.display - 2);
    expect(r.received).toBeGreaterThanOrEqual(0.8 * r.drawn);
    expect(r.turned_deg).toBeGreaterThan(5);
    expect(app.errors).toEqual([]);
  });
});
