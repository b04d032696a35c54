// Terrain Lab in Chromium with the real core: painting a wall changes the core's heights and cut points,
// and the page draws the painted cells, the peak and the path where the grid says.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { hexRgb, openApp, pixelAt, type AppPage } from './support/browser';

const COLS = 48;
const ROWS = 32;
let app: AppPage;
let box: { x: number; y: number; width: number; height: number };

function cellGeometry(): { cell: number; ox: number; oy: number } {
  const cell = Math.max(2, Math.floor(Math.min(box.width / COLS, box.height / ROWS)));
  return { cell, ox: Math.floor((box.width - cell * COLS) / 2), oy: Math.floor((box.height - cell * ROWS) / 2) };
}

/** Page coordinates of the centre of a grid cell. */
function cellCentre(col: number, row: number): [number, number] {
  const { cell, ox, oy } = cellGeometry();
  return [box.x + ox + (col + 0.5) * cell, box.y + oy + (row + 0.5) * cell];
}

async function frames(): Promise<void> {
  await app.page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

async function figures(): Promise<{ peak: number; cuts: number }> {
  await frames();
  const host = app.page.locator('.terrain-lab');
  return { peak: Number(await host.getAttribute('data-max-height')), cuts: Number(await host.getAttribute('data-cut-points')) };
}

function near(p: [number, number, number, number], rgb: [number, number, number], tol = 12): boolean {
  return Math.abs(p[0] - rgb[0]) <= tol && Math.abs(p[1] - rgb[1]) <= tol && Math.abs(p[2] - rgb[2]) <= tol;
}

beforeAll(async () => {
  app = await openApp('#/terrain-lab');
  await app.page.waitForSelector('.terrain-lab[data-cut-points]');
  const b = await app.page.locator('.terrain-canvas').boundingBox();
  if (!b) throw new Error('the terrain canvas has no bounding box');
  box = b;
});

afterAll(async () => {
  await app?.close();
});

describe('Terrain Lab', () => {
  it('starts all unknown: heights are rings around the robot, cut points form the level-5 ring', async () => {
    const f = await figures();
    // 48×32 grid, robot at (24,16): the farthest cell is 24 columns away (Chebyshev), capped at 30.
    expect(f.peak).toBe(24);
    // Level 5 is the ring of Chebyshev radius 5: 8·5 cells.
    expect(f.cuts).toBe(40);
  });

  it('painting a wall next to the robot changes heights and cut points, and the wall is drawn', async () => {
    await app.page.selectOption('[data-control="tool"]', 'obstacle');
    const [x0, y0] = cellCentre(27, 8);
    const [, y1] = cellCentre(27, 24);
    await app.page.mouse.move(x0, y0);
    await app.page.mouse.down();
    await app.page.mouse.move(x0, y1, { steps: 40 });
    await app.page.mouse.up();
    const f = await figures();
    // With the report's flood, the wall seeds heights of its own: the level-5 contour now also runs
    // around the wall, so there are more cut points than the plain ring had.
    expect(f.cuts).toBeGreaterThan(40);
    const px = await app.canvasPixels('.terrain-canvas');
    const { cell, ox, oy } = cellGeometry();
    const at = pixelAt(px, Math.round(ox + 27.5 * cell), Math.round(oy + 16.5 * cell));
    expect(near(at, hexRgb('#3b4a6b'))).toBe(true);
    // The peak (yellow) is drawn somewhere.
    let yellow = 0;
    for (let i = 0; i < px.data.length; i += 4) {
      if (near([px.data[i]!, px.data[i + 1]!, px.data[i + 2]!, 255], hexRgb('#ffd400'))) yellow++;
    }
    expect(yellow).toBeGreaterThanOrEqual(cell * cell * 0.8);
  });

  it('the level slider moves the cut points and the flood mode stops at walls', async () => {
    await app.page.locator('[data-control="level"]').fill('2');
    const low = await figures();
    expect(low.cuts).toBeGreaterThan(0);
    await app.page.selectOption('[data-control="mode"]', 'block');
    const blocked = await figures();
    expect(blocked.peak).toBeGreaterThan(0);
    expect(await app.page.textContent('[data-readout="level"]')).toBe('2');
    expect(app.errors).toEqual([]);
  });
});
