// The Spline Lab in a real Chromium with the real WASM core: the user's clicks become way points, the
// core's curves are drawn where geometry says they must be, the speed plot appears, kernels switch.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { PALETTE } from '../../web/src/labs/spline-lab/palette';
import { LAB_WORLD, ViewTransform } from '../../web/src/labs/spline-lab/view';
import { changedPixels, colourNear, hexRgb, openApp, type AppPage, type CanvasPixels } from './support/browser';
import { WAIT_MS, poll } from './support/wait';

let app: AppPage;
let view: ViewTransform;
let box: { x: number; y: number; width: number; height: number };

const CURVE = hexRgb(PALETTE.curve);
const LEFT = hexRgb(PALETTE.left);
const RIGHT = hexRgb(PALETTE.right);

/** Page coordinates of a floor point (mm), for page.mouse. */
function pagePoint(x_mm: number, y_mm: number): [number, number] {
  const [cx, cy] = view.toCanvas(x_mm, y_mm);
  return [box.x + cx, box.y + cy];
}

/** Waits two animation frames: the page computes and draws on requestAnimationFrame after input. */
async function frames(): Promise<void> {
  await app.page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

async function readout(name: string): Promise<string> {
  await frames();
  return (await app.page.textContent(`[data-readout="${name}"]`)) ?? '';
}

async function floorPixels(): Promise<CanvasPixels> {
  await frames();
  return app.canvasPixels('.floor-canvas');
}

beforeAll(async () => {
  app = await openApp('#/spline-lab');
  await app.page.waitForSelector('.floor-canvas');
  await app.page.waitForSelector('.lab-status[data-state="hint"]');
  const b = await app.page.locator('.floor-canvas').boundingBox();
  if (!b) throw new Error('the floor canvas has no bounding box');
  box = b;
  view = ViewTransform.fit(LAB_WORLD, Math.floor(b.width), Math.floor(b.height));
});

afterAll(async () => {
  await app?.close();
});

describe('Spline Lab', () => {
  it('draws the curve and the wheel curves where they belong after three clicks on a straight line', async () => {
    const empty = await floorPixels();
    const emptyPlot = await app.canvasPixels('.plot-canvas');
    const y = 1400;
    for (const x of [1000, 2000, 3000]) await app.page.mouse.click(...pagePoint(x, y));
    const drawn = await floorPixels();
    expect(await readout('waypoints')).toBe('3');
    await app.page.waitForSelector('.lab-status[data-state="ok"]');

    // Along the path (away from the way-point markers) the navigation curve is drawn; it was not before.
    const offset_px = view.px(129);
    for (const x of [1250, 1500, 1750, 2300, 2600, 2800]) {
      const [cx, cy] = view.toCanvas(x, y);
      expect(colourNear(empty, cx, cy, CURVE), `no curve colour at ${x} mm before clicking`).toBe(false);
      expect(colourNear(drawn, cx, cy, CURVE), `curve colour at (${x}, ${y}) mm`).toBe(true);
      // Heading +x with y down: the robot's left is up on screen (−y), the right wheel below.
      expect(colourNear(drawn, cx, cy - offset_px, LEFT), `left wheel curve 129 mm above, at ${x} mm`).toBe(true);
      expect(colourNear(drawn, cx, cy + offset_px, RIGHT), `right wheel curve 129 mm below, at ${x} mm`).toBe(true);
      expect(colourNear(drawn, cx, cy - offset_px, RIGHT, 2, 20)).toBe(false);
    }
    expect(changedPixels(empty, drawn)).toBeGreaterThan(500);

    // A straight 2 m path at the default 200 mm/s: both wheels at the target speed, 2000 mm long.
    expect(await readout('path-length')).toBe('2,000 mm');
    expect(await readout('max-speed')).toBe('200.0 mm/s');
    const ticks = Number(await readout('ticks'));
    expect(ticks).toBeGreaterThanOrEqual(95); // 2000 mm / (200 mm/s × 0.1 s) = 100 ticks
    expect(ticks).toBeLessThanOrEqual(105);

    // The speed plot appeared: its canvas now holds the wheel-speed series' colours.
    const plot = await app.canvasPixels('.plot-canvas');
    expect(changedPixels(emptyPlot, plot)).toBeGreaterThan(200);
    let seriesPixels = 0;
    for (let yy = 0; yy < plot.height; yy += 1) {
      for (let xx = 0; xx < plot.width; xx += 3) if (colourNear(plot, xx, yy, RIGHT, 0, 30) || colourNear(plot, xx, yy, LEFT, 0, 30)) seriesPixels++;
    }
    expect(seriesPixels).toBeGreaterThan(50);
    await app.screenshot('spline-lab-straight');
  });

  it('drags a way point and redraws the curve through its new place', async () => {
    const before = await floorPixels();
    await app.page.mouse.move(...pagePoint(2000, 1400));
    await app.page.mouse.down();
    await app.page.mouse.move(...pagePoint(2000, 800), { steps: 8 });
    await app.page.mouse.up();
    const after = await floorPixels();
    expect(changedPixels(before, after)).toBeGreaterThan(500);
    // The curve interpolates its nodes: it passes through the moved way point (just beside the marker).
    const [cx, cy] = view.toCanvas(2000, 800);
    expect(colourNear(after, cx + 12, cy, CURVE, 3) || colourNear(after, cx - 12, cy, CURVE, 3)).toBe(true);
    expect(Number((await readout('path-length')).replace(/[^0-9.]/g, ''))).toBeGreaterThan(2000);
  });

  it('switches the kernel and the drawing changes with it', async () => {
    const natural = await floorPixels();
    const lengthNatural = await readout('path-length');
    await app.page.selectOption('#kernel', 'catmull-rom');
    const catmull = await floorPixels();
    await app.page.waitForSelector('.lab-status[data-state="ok"]');
    expect(changedPixels(natural, catmull)).toBeGreaterThan(100);
    expect(await readout('path-length')).not.toBe(lengthNatural);
    await app.page.selectOption('#kernel', 'clamped');
    await app.page.waitForSelector('.lab-status[data-state="ok"]');
    await app.screenshot('spline-lab');
    await app.page.selectOption('#kernel', 'natural');
  });

  it('plays the path back: the button toggles and the footprint moves over the floor', async () => {
    const still = await floorPixels();
    await app.page.click('[data-action="play"]');
    expect(await app.page.textContent('[data-action="play"]')).toContain('Stop');
    const playing = await poll(floorPixels, (p) => changedPixels(still, p) > 50, WAIT_MS, 'the footprint to move');
    expect(changedPixels(still, playing)).toBeGreaterThan(50);
    await app.page.click('[data-action="play"]');
    expect(await app.page.textContent('[data-action="play"]')).toContain('Play');
  });

  it('shows the core’s own message for a setting it rejects, and recovers', async () => {
    await app.page.fill('#target_speed_mm_s', '900');
    await app.page.waitForSelector('.lab-status[data-state="error"]');
    const msg = (await app.page.textContent('.lab-status')) ?? '';
    expect(msg).toMatch(/900/);
    await app.page.fill('#target_speed_mm_s', '200');
    await app.page.waitForSelector('.lab-status[data-state="ok"]');
  });

  it('removes way points with a right-click and with the Delete key', async () => {
    await app.page.mouse.click(...pagePoint(3000, 1400), { button: 'right' });
    expect(await readout('waypoints')).toBe('2');
    await app.page.mouse.click(box.x + 2, box.y + 2, { button: 'left' }); // a new point selects itself…
    expect(await readout('waypoints')).toBe('3');
    await app.page.keyboard.press('Delete'); // …and Delete removes the selected point
    expect(await readout('waypoints')).toBe('2');
    await app.page.keyboard.press('Delete'); // nothing selected: removes the last one
    expect(await readout('waypoints')).toBe('1');
    await app.page.waitForSelector('.lab-status[data-state="hint"]');
    expect(await readout('ticks')).toBe('–');
  });

  it('logged no errors in the console', () => {
    expect(app.errors).toEqual([]);
  });
});
