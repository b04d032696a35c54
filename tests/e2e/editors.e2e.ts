// The Task Editor, the Nav Point tool and the Settings Editor in a real Chromium against the emulated
// Create: three way points clicked on the viewport, a Spline Navigation task queued from the editor's
// form, the emulated robot (ground truth) ending near the last point while the task shows Finished;
// a setting changed, refused when out of range, kept across a reload and used by the new core.
import { afterEach, describe, expect, it } from 'vitest';
import type { AppPage } from './support/browser';
import { openConnected, type Pose } from './support/app';
import { until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/** Page coordinates of a floor point in viewport 1 (its camera, its canvas's place on the page). */
async function screenOf(a: AppPage, x_mm: number, y_mm: number): Promise<[number, number]> {
  return a.page.evaluate(
    ([x, y]) => {
      const vp = (window as any).__emss.viewports()[0];
      const c = vp.camera;
      const r = vp.canvas.getBoundingClientRect();
      return [r.left + (x - c.cx_mm) * c.px_per_mm + c.width_px / 2, r.top + (y - c.cy_mm) * c.px_per_mm + c.height_px / 2] as [number, number];
    },
    [x_mm, y_mm],
  );
}

describe('editors on the emulator', () => {
  it('three nav points clicked on the viewport, a Spline Navigation task queued in the Task Editor: the robot arrives and the task shows Finished', async () => {
    // nav2_depot: open floor around the start (14675, 7475) for several metres to the right and up.
    app = await openConnected('#/interface?map=nav2_depot', { truth: true, editors: true });
    const { page } = app;
    const vp = page.locator('[data-viewport="1"]');
    await vp.locator('label', { hasText: 'Follow' }).locator('input').uncheck(); // keep the camera still while clicking
    await vp.locator('button[data-tool="nav"]').click();
    const want: [number, number][] = [[15675, 7175], [16675, 6475], [17675, 6975]];
    for (const [x, y] of want) {
      const [sx, sy] = await screenOf(app, x, y);
      await page.mouse.click(sx, sy);
    }
    const mmPerPx = await page.evaluate(() => 1 / (window as any).__emss.viewports()[0].camera.px_per_mm);
    const nav = (await page.evaluate(() => (window as any).__emssEditors.navPoints())) as [number, number][];
    expect(nav).toHaveLength(3);
    nav.forEach(([x, y], i) => expect(Math.hypot(x - want[i]![0], y - want[i]![1])).toBeLessThan(1.5 * mmPerPx));
    // The curve is planned live through the points.
    const curve = (await page.evaluate(() => (window as any).__emssEditors.curve())) as { curve: [number, number][] } | null;
    expect(curve?.curve.length).toBeGreaterThan(10);
    for (const [x, y] of nav) expect(Math.min(...curve!.curve.map(([cx, cy]) => Math.hypot(cx - x, cy - y)))).toBeLessThan(5);
    // Drag the middle point a little: the curve follows.
    const [mx, my] = await screenOf(app, nav[1]![0], nav[1]![1]);
    await page.mouse.move(mx, my);
    await page.mouse.down();
    await page.mouse.move(mx + 4, my + 4, { steps: 3 });
    await page.mouse.up();
    const moved = (await page.evaluate(() => (window as any).__emssEditors.navPoints())) as [number, number][];
    expect(moved).toHaveLength(3);
    expect(Math.hypot(moved[1]![0] - nav[1]![0] - 4 * mmPerPx, moved[1]![1] - nav[1]![1] - 4 * mmPerPx)).toBeLessThan(1.5 * mmPerPx);
    await app.screenshot('editors-nav-points');

    // Queue Spline Navigation from the form, its points field left empty (= the viewport's points).
    await page.selectOption('#task-kind', 'spline-navigation');
    await expect.poll(() => page.locator('#task-editor input[data-param="nav"]').getAttribute('placeholder')).toContain('nav points');
    await page.click('#task-add');
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'spline-navigation'), undefined, { timeout: 30_000 });
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.state === 'Running'), undefined, { timeout: 30_000 });
    await app.screenshot('editors-task-running');
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'spline-navigation' && t.state !== 'Running' && t.state !== 'Waiting'), undefined, { timeout: 90_000 });
    const rows = (await page.evaluate(() => (window as any).__emssEditors.tasks())) as { state: string; reason?: string; progress: number }[];
    expect(rows[0]!.state, rows[0]!.reason).toBe('Finished');
    await until(page, () => document.querySelector('#task-editor .ed-task')?.getAttribute('data-state') === 'Finished'); // the editor's next poll
    const row = page.locator('#task-editor .ed-task').first();
    expect(await row.getAttribute('data-state')).toBe('Finished');
    expect(await row.locator('.ed-task-state').textContent()).toBe('Finished');
    expect(await row.locator('.ed-task-pct').textContent()).toBe('100%');
    const truth = (await page.evaluate(() => (window as any).__emss.truth())) as Pose;
    const last = moved[2]!;
    const miss = Math.hypot(truth.x_mm - last[0], truth.y_mm - last[1]);
    console.log(`Spline Navigation: true end (${truth.x_mm.toFixed(0)}, ${truth.y_mm.toFixed(0)}) mm, ${miss.toFixed(0)} mm from the last nav point`);
    expect(miss).toBeLessThan(150);
    await app.screenshot('editors-task-finished');
    expect(app.errors).toEqual([]);
  });

  it('the Task tool queues a Straight Path Move at the clicked point; Env Info reads the maps under the cursor', async () => {
    app = await openConnected('#/interface?map=nav2_depot', { truth: true, editors: true });
    const { page } = app;
    const vp = page.locator('[data-viewport="1"]');
    await vp.locator('label', { hasText: 'Follow' }).locator('input').uncheck();
    await vp.locator('button[data-tool="env"]').click();
    const start = (await page.evaluate(() => (window as any).__emss.truth())) as Pose;
    const [hx, hy] = await screenOf(app, start.x_mm + 1000, start.y_mm);
    await page.mouse.move(hx, hy);
    await expect.poll(() => vp.locator('[data-readout="env"]').textContent()).toMatch(/physical: floor · heat open \d+%, collision \d+% · 1\.0\d m from the robot/);
    await vp.locator('button[data-tool="task"]').click();
    const [tx, ty] = await screenOf(app, start.x_mm + 1000, start.y_mm);
    expect(Math.hypot(tx - hx, ty - hy)).toBeLessThan(0.5); // the toolbar kept its height: no shift
    await page.mouse.click(tx, ty);
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'straight-path' && t.state === 'Finished'), undefined, { timeout: 30_000 });
    const truth = (await page.evaluate(() => (window as any).__emss.truth())) as Pose;
    const task = (await page.evaluate(() => (window as any).__emssEditors.tasks()[0])) as { figures: Record<string, unknown> };
    console.log(`Straight Path Move from (${start.x_mm}, ${start.y_mm}): true end (${truth.x_mm.toFixed(0)}, ${truth.y_mm.toFixed(0)}) mm; figures ${JSON.stringify(task.figures)}`);
    expect(Math.hypot(truth.x_mm - (start.x_mm + 1000), truth.y_mm - start.y_mm)).toBeLessThan(120);
    expect(app.errors).toEqual([]);
  });

  it('a changed setting is validated inline, reaches the running core, and is kept across a reload', async () => {
    app = await openConnected('#/interface?map=turtlebot3_world', { truth: true, editors: true });
    const { page } = app;
    await page.click('#settings-editor > summary');
    await page.fill('#settings-editor input[type=search]', 'watchdog');
    const field = page.locator('#settings-editor input[data-setting="controller.watchdog_ms"]');
    await field.waitFor({ state: 'visible' });
    // Out of range: refused beside the field with the core's message, nothing changes.
    await field.fill('5');
    await field.press('Enter');
    await field.dispatchEvent('change');
    const err = page.locator('#settings-editor [data-key="controller.watchdog_ms"] .ed-error');
    await expect.poll(() => err.textContent()).toMatch(/controller\.watchdog_ms: value 5 is outside the allowed range \[50, 1000\] ms/);
    expect(await page.evaluate(() => localStorage.getItem('emss.settings.v1'))).toBeNull();
    // In range: kept, and the running core uses it at once.
    await field.fill('750');
    await field.dispatchEvent('change');
    await expect.poll(() => err.textContent()).toBe('');
    await page.waitForFunction(() => (window as any).__emss.snapshot()?.watchdog?.timeout_ms === 750, undefined, { timeout: 30_000 });
    expect(JSON.parse((await page.evaluate(() => localStorage.getItem('emss.settings.v1')))!)).toEqual({ 'controller.watchdog_ms': 750 });
    // A broken import changes nothing and says why.
    await page.fill('#settings-editor textarea', 'CONTROLLER_WATCHDOG=abc\nNOT_A_SETTING=1');
    await page.click('#settings-import');
    await expect.poll(() => page.textContent('#settings-status')).toMatch(/^Nothing was imported/);
    expect(await field.inputValue()).toBe('750');

    await page.reload();
    await page.waitForFunction(() => (window as any).__emss?.link() === 'connected', undefined, { timeout: 30_000 });
    await page.waitForFunction(() => (window as any).__emssEditors?.ready(), undefined, { timeout: 30_000 });
    await page.click('#settings-editor > summary');
    await page.fill('#settings-editor input[type=search]', 'watchdog');
    expect(await page.locator('#settings-editor input[data-setting="controller.watchdog_ms"]').inputValue()).toBe('750');
    // The new core was created with the kept setting.
    await page.waitForFunction(() => (window as any).__emss.snapshot()?.watchdog?.timeout_ms === 750, undefined, { timeout: 30_000 });
    await app.screenshot('editors-settings');
    // Reset all: back to the default, storage cleared.
    await page.click('#settings-reset-all');
    expect(await page.locator('#settings-editor input[data-setting="controller.watchdog_ms"]').inputValue()).not.toBe('750');
    expect(await page.evaluate(() => localStorage.getItem('emss.settings.v1'))).toBeNull();
    expect(app.errors).toEqual([]);
  });

  it('shows when each setting applies, colours as a colour input, and the page controls are settings', async () => {
    app = await openConnected('#/interface?map=turtlebot3_world', { truth: true, editors: true });
    const { page } = app;
    await page.click('#settings-editor > summary');
    const applies = (key: string) => page.getAttribute(`#settings-editor [data-key="${key}"] .ed-applies`, 'data-applies');
    expect(await applies('controller.watchdog_ms')).toBe('now');
    expect(await applies('tracker.kind')).toBe('connect');
    expect(await page.locator('#settings-editor input[type=color][data-setting="heat_map.open_area_color"]').inputValue()).toBe('#00c000');
    // The page's block distance is the setting: changed on the page, it shows in the editor and is saved.
    const dist = page.locator('input[aria-label="Block distance mm"]');
    expect(await dist.inputValue()).toBe('500');
    await dist.fill('700');
    await dist.dispatchEvent('change');
    await page.fill('#settings-editor input[type=search]', 'block distance');
    await expect.poll(() => page.locator('#settings-editor input[data-setting="block_drive.distance_mm"]').inputValue()).toBe('700');
    expect(JSON.parse((await page.evaluate(() => localStorage.getItem('emss.settings.v1')))!)).toEqual({ 'block_drive.distance_mm': 700 });
    expect(app.errors).toEqual([]);
  });
});
