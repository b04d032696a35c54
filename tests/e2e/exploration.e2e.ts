// The robot's exploration map in the Interface, in a real Chromium against the emulated Create: a Spline
// Discovery queued from the Task Editor on a bundled floor plan, and the viewport's Exploration layer —
// drawn from the Core's own map (tracked pose, IR, bumps; never the emulator's ground truth) — grows
// while the robot explores. Screenshots go to artifacts/e2e/.
import { afterEach, describe, expect, it } from 'vitest';
import type { AppPage, CanvasPixels } from './support/browser';
import { openConnected } from './support/app';
import { coreTime, frames, until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/** Viewport 1 shows only the given layers, the camera still (no follow). */
async function onlyLayers(a: AppPage, on: string[]): Promise<void> {
  const vp = a.page.locator('[data-viewport="1"]');
  for (const layer of ['grid', 'physical', 'exploration', 'heat', 'objects']) {
    const box = vp.locator(`input[data-layer="${layer}"]`);
    if ((await box.isChecked()) !== on.includes(layer)) await box.setChecked(on.includes(layer));
  }
  await vp.locator('label', { hasText: 'Follow' }).locator('input').uncheck();
  await vp.locator('button:has-text("Fit map")').click();
  await frames(a.page); // drawn with these layers and the fitted camera
}

// The empty viewport is #0b1015; with only the Exploration layer on, anything clearly different from it
// (above the scale bar in the bottom-left corner) is a robot-map cell.
const BG = [11, 16, 21];
const SCALE_BAR_PX = 44;
function classify(p: CanvasPixels): { painted: number; green: number; red: number } {
  let painted = 0;
  let green = 0;
  let red = 0;
  for (let y = 0; y < p.height - SCALE_BAR_PX; y++) {
    for (let x = 0; x < p.width; x++) {
      const i = (y * p.width + x) * 4;
      const [r, g, b] = [p.data[i]!, p.data[i + 1]!, p.data[i + 2]!];
      if (Math.abs(r - BG[0]!) + Math.abs(g - BG[1]!) + Math.abs(b - BG[2]!) < 24) continue;
      painted++;
      if (g > r + 25 && g > b + 10) green++;
      if (r > g + 60 && r > b + 60) red++;
    }
  }
  return { painted, green, red };
}

interface MapState {
  known: number;
  snapshotKnown: number;
  version: number;
  tiles: number;
}
const mapState = (a: AppPage): Promise<MapState> =>
  a.page.evaluate(() => {
    const w = window as any;
    const e = w.__emss.exploration();
    const s = w.__emss.snapshot();
    return { known: e.known_cells, snapshotKnown: s?.exploration_known_cells ?? -1, version: e.version, tiles: e.tiles };
  });

describe('the robot map in the Interface', () => {
  it('a Spline Discovery queued in the Task Editor makes the Exploration layer grow', async () => {
    app = await openConnected('#/interface?map=turtlebot3_world', { truth: true, editors: true });
    const { page } = app;
    await onlyLayers(app, ['exploration']);
    // The first frames already mark the footprint at the start: the layer is there before any task.
    await page.waitForFunction(() => (window as any).__emss.exploration().known_cells > 0, undefined, { timeout: 30_000 });
    const before = await mapState(app);
    const px0 = classify(await app.canvasPixels('[data-viewport="1"] canvas'));
    console.log(`before: ${JSON.stringify(before)}, pixels ${JSON.stringify(px0)}`);
    expect(before.snapshotKnown).toBeGreaterThan(0);
    expect(px0.painted).toBeGreaterThan(0);

    const kinds = await page.locator('#task-kind option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
    expect(kinds).toContain('spline-discovery');
    await page.selectOption('#task-kind', 'spline-discovery');
    await page.click('#task-add');
    await page.waitForFunction(() => (window as any).__emssEditors.tasks().some((t: any) => t.name === 'spline-discovery' && t.state === 'Running'), undefined, { timeout: 30_000 });

    // Known cells (the page's store and the core's snapshot) over a few seconds of exploring.
    const series: MapState[] = [before];
    for (let i = 0; i < 4; i++) {
      await coreTime(page, 2000); // two seconds of the robot's exploring
      series.push(await mapState(app));
    }
    console.log(`known cells: ${series.map((s) => s.known).join(' → ')}; snapshot: ${series.map((s) => s.snapshotKnown).join(' → ')}`);
    const after = series[series.length - 1]!;
    // The robot sees and sweeps new floor: clearly more cells known, and the count never drops (a cell
    // only changes state, it is never forgotten).
    expect(after.known).toBeGreaterThan(before.known * 2);
    for (let i = 1; i < series.length; i++) expect(series[i]!.known).toBeGreaterThanOrEqual(series[i - 1]!.known);
    expect(after.version).toBeGreaterThan(before.version);
    // The page's copy agrees with the core's snapshot (within a frame of exploring).
    expect(Math.abs(after.known - after.snapshotKnown)).toBeLessThan(0.2 * after.known + 50);
    // The default localisation (walls) says how far off the position may be, more the farther it drove:
    // what the viewport draws as the tracked pose's ellipse.
    const { uncertainty, drawn } = await page.evaluate(() => {
      const w = window as any;
      return { uncertainty: w.__emss.snapshot()?.localisation?.position ?? null, drawn: w.__emss.trackedUncertainty().cov_mm2 };
    });
    console.log(`position uncertainty after exploring: ${JSON.stringify(uncertainty)}; given to the viewports: ${JSON.stringify(drawn)}`);
    expect(uncertainty).not.toBeNull();
    expect(uncertainty.sd_x_mm).toBeGreaterThan(5);
    expect(uncertainty.sd_y_mm).toBeGreaterThan(5);
    expect(Number.isFinite(uncertainty.cov_xy_mm2)).toBe(true);
    // The viewports draw the ellipse from what the snapshot of the same moment says (a frame apart at most).
    expect(drawn).not.toBeNull();
    expect(Math.sqrt(drawn.xx)).toBeCloseTo(uncertainty.sd_x_mm, -1);
    expect(Math.sqrt(drawn.yy)).toBeCloseTo(uncertainty.sd_y_mm, -1);

    await frames(page, 3); // one more drawn frame with the last tiles
    const px1 = classify(await app.canvasPixels('[data-viewport="1"] canvas'));
    console.log(`after: pixels ${JSON.stringify(px1)}`);
    expect(px1.painted).toBeGreaterThan(px0.painted * 2);
    expect(px1.green).toBeGreaterThan(px0.green); // the footprint (Open) trail grew
    await app.screenshot('exploration-layer-only');

    // Over the floor plan with every layer: what a user sees.
    await onlyLayers(app, ['grid', 'physical', 'exploration', 'heat', 'objects']);
    await app.screenshot('exploration-spline-discovery');
    expect(app.errors).toEqual([]);
  });

  it('the Exploration layer can be switched off per viewport', async () => {
    app = await openConnected('#/interface?map=turtlebot3_world', { truth: true, editors: true });
    const { page } = app;
    await onlyLayers(app, ['exploration']);
    await until(page, () => (window as any).__emss.exploration().known_cells > 0);
    await frames(page, 3); // drawn with those cells
    expect(classify(await app.canvasPixels('[data-viewport="1"] canvas')).painted).toBeGreaterThan(0);
    await onlyLayers(app, []);
    expect(classify(await app.canvasPixels('[data-viewport="1"] canvas')).painted).toBe(0);
    expect(app.errors).toEqual([]);
  });
});
