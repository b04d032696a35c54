// The Plots panel in a real Chromium with the emulated Create: pick signals from the checklist, see
// uPlot draw them in their colours, drive and see the tracked speed rise, pause (the picture holds while
// the robot's time goes on), hover for values in the legend, scroll back, and export the shown window
// as a CSV whose header carries the units and whose rows are the window's samples.
import { readFileSync } from 'node:fs';
import { afterEach, describe, expect, it } from 'vitest';
import { changedPixels, colourNear, hexRgb, openApp, type AppPage, type CanvasPixels } from './support/browser';
import { coreTime, frames, until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

const CHART_CANVAS = '#plot-chart canvas';

/** Pixels of the chart near the series colour, anywhere on the canvas. */
function colourCount(p: CanvasPixels, hex: string): number {
  const rgb = hexRgb(hex);
  let n = 0;
  for (let y = 0; y < p.height; y += 2) for (let x = 0; x < p.width; x += 2) if (colourNear(p, x, y, rgb, 0, 30)) n++;
  return n;
}

interface Csv {
  header: string[];
  rows: number[][];
}

function parseCsv(text: string): Csv {
  const [head, ...lines] = text.trimEnd().split('\n');
  return { header: head!.split(','), rows: lines.map((l) => l.split(',').map((c) => (c === '' ? NaN : Number(c)))) };
}

async function exportCsv(a: AppPage): Promise<Csv> {
  const [download] = await Promise.all([a.page.waitForEvent('download'), a.page.click('#plot-export')]);
  expect(download.suggestedFilename()).toMatch(/^emss-plot-.*\.csv$/);
  return parseCsv(readFileSync((await download.path())!, 'utf8'));
}

async function samplesShown(a: AppPage): Promise<number> {
  return a.page.evaluate(() => Number(/^(\d+) samples/.exec(document.querySelector('#plot-status')?.textContent ?? '')?.[1]));
}

describe('the Plots panel', () => {
  it('plots picked signals, pauses, shows values on hover, scrolls back and exports the window as CSV', async () => {
    app = await openApp('#/interface?map=aws_small_house');
    const page = app.page;
    await until(page, () => (window as any).__emss?.link() === 'connected');
    await page.click('#tab-plots');
    await until(page, () => document.querySelector('input[data-signal="voltage_mv"]') && document.querySelector('input[data-signal="tracked.speed_mm_s"]'));

    // Only the two signals this test picks: the defaults off, voltage and the tracked speed on.
    const ticked = page.locator('#plot-signals input:checked');
    while ((await ticked.count()) > 0) await ticked.first().uncheck();
    await page.locator('input[data-signal="voltage_mv"]').check();
    await page.locator('input[data-signal="tracked.speed_mm_s"]').check();
    await page.selectOption('#plot-window', '10000');
    await until(page, () => document.querySelectorAll('#plot-chart .u-legend .u-series').length === 3); // t + 2 signals
    const legend = await page.locator('#plot-chart .u-legend .u-series th').allTextContents();
    expect(legend.map((s) => s.trim())).toEqual(['t', 'voltage_mv (mV)', 'tracked.speed_mm_s (mm/s)']);

    // 11 s of the robot standing, then forward for 1.5 s of its time: the speed line leaves zero, and
    // there is more than one 10-s window to scroll back over.
    await coreTime(page, 11_000);
    await page.locator('body').click({ position: { x: 5, y: 5 } });
    await page.keyboard.down('ArrowUp');
    await coreTime(page, 1500);
    await page.keyboard.up('ArrowUp');
    await coreTime(page, 500);
    await frames(page, 3);
    const live = await app.canvasPixels(CHART_CANVAS);
    expect(colourCount(live, '#4cc9f0')).toBeGreaterThan(20); // voltage, the first colour
    expect(colourCount(live, '#ffd166')).toBeGreaterThan(20); // the tracked speed, the second

    // Pause: the robot's time goes on, the picture stays.
    await page.click('#plot-pause');
    await expect.poll(() => page.locator('#plot-status').textContent()).toMatch(/\(paused\)/);
    await frames(page, 2);
    const held = await app.canvasPixels(CHART_CANVAS);
    await coreTime(page, 1000);
    await frames(page, 3);
    expect(changedPixels(held, await app.canvasPixels(CHART_CANVAS))).toBe(0);

    // Hover the middle of the plot: the legend shows the time and both values with their units.
    const over = (await page.locator('#plot-chart .u-over').boundingBox())!;
    await page.mouse.move(over.x + over.width * 0.9, over.y + over.height / 2);
    await until(page, () => /\d mV$/.test(document.querySelectorAll('#plot-chart .u-legend .u-value')[1]?.textContent ?? ''));
    const values = await page.locator('#plot-chart .u-legend .u-value').allTextContents();
    expect(values[0]).toMatch(/^\d+\.\d\d s$/);
    expect(values[1]).toMatch(/^\d+ mV$/);
    expect(values[2]).toMatch(/^-?[\d.]+ mm\/s$/);

    // The CSV of the shown (paused) window: the header with units, a row per sample, 10 s of them.
    const csv = await exportCsv(app);
    expect(csv.header).toEqual(['time_s', 'voltage_mv (mV)', 'tracked.speed_mm_s (mm/s)']);
    expect(csv.rows.length).toBe(await samplesShown(app));
    const times = csv.rows.map((r) => r[0]!);
    for (let i = 1; i < times.length; i++) expect(times[i]!).toBeGreaterThan(times[i - 1]!);
    expect(times[times.length - 1]! - times[0]!).toBeLessThanOrEqual(10);
    expect(times[times.length - 1]! - times[0]!).toBeGreaterThan(9.9); // a full window
    for (const r of csv.rows) expect(r[1]).toBeGreaterThan(10_000); // a Create pack reads 12–17 V
    const speeds = csv.rows.map((r) => r[2]!).filter((v) => !Number.isNaN(v));
    expect(Math.max(...speeds)).toBeGreaterThan(50); // it drove forward
    expect(Math.min(...speeds)).toBeGreaterThan(-5); // and never backed up
    const pausedEnd = times[times.length - 1]!;

    // Scroll back to the oldest window (Home on the slider): the export ends earlier.
    await page.mouse.move(0, 0);
    await page.focus('#plot-scroll');
    await page.keyboard.press('Home');
    await frames(page, 2);
    const back = await exportCsv(app);
    expect(back.rows.length).toBeGreaterThan(0);
    expect(back.rows[back.rows.length - 1]![0]!).toBeLessThan(pausedEnd - 0.5);

    // Live again: the window follows the newest sample.
    await page.click('#plot-pause');
    await coreTime(page, 300);
    await frames(page, 2);
    const again = await exportCsv(app);
    expect(again.rows[again.rows.length - 1]![0]!).toBeGreaterThan(pausedEnd);
    expect(app.errors).toEqual([]);
    await app.screenshot('plots');
  });
});
