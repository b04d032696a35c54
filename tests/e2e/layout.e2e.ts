// The Interface's layout survives a reload (localStorage): the number of viewports, each one's layers
// and Follow, the data panel's tab and the two splits — changed with the mouse like a user would; Reset
// layout puts the defaults back, also after the next reload.
import { afterEach, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { openApp, type AppPage } from './support/browser';
import { until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

async function loaded(page: Page): Promise<void> {
  await until(page, () => (window as any).__emss?.link() === 'connected');
}

async function drag(page: Page, selector: string, dx: number, dy: number): Promise<void> {
  const b = (await page.locator(selector).boundingBox())!;
  const [x, y] = [b.x + b.width / 2, b.y + b.height / 2];
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + dx / 2, y + dy / 2);
  await page.mouse.move(x + dx, y + dy);
  await page.mouse.up();
}

const box = (page: Page, vp: number, layer: string) => page.locator(`[data-viewport="${vp}"] input[data-layer="${layer}"]`);

describe('the Interface layout', () => {
  it('is remembered across a reload and can be reset', async () => {
    app = await openApp('#/interface');
    const { page } = app;
    await loaded(page);
    const side0 = (await page.locator('.emss-if .side').boundingBox())!.width;
    const data0 = (await page.locator('.emss-if .data').boundingBox())!.height;
    await box(page, 1, 'heat').uncheck();
    await page.click('#add-viewport');
    await box(page, 2, 'grid').uncheck();
    await page.locator('[data-viewport="2"] input[data-follow]').uncheck();
    await page.click('#tab-sensors');
    await drag(page, '#split-data', 0, -100);
    await drag(page, '#split-side', 60, 0);
    const side1 = (await page.locator('.emss-if .side').boundingBox())!.width;
    const data1 = (await page.locator('.emss-if .data').boundingBox())!.height;
    expect(side1 - side0).toBeGreaterThan(50);
    expect(data1 - data0).toBeGreaterThan(90);

    await page.reload({ waitUntil: 'load' });
    await loaded(page);
    expect(await page.locator('[data-viewport]').count()).toBe(2);
    expect(await box(page, 1, 'heat').isChecked()).toBe(false);
    expect(await box(page, 1, 'grid').isChecked()).toBe(true);
    expect(await box(page, 2, 'grid').isChecked()).toBe(false);
    expect(await box(page, 2, 'heat').isChecked()).toBe(true);
    expect(await page.locator('[data-viewport="2"] input[data-follow]').isChecked()).toBe(false);
    expect(await page.locator('#tab-sensors').getAttribute('aria-selected')).toBe('true');
    expect(await page.locator('.emss-if .panel.sensors').isVisible()).toBe(true);
    expect(await page.locator('.emss-if .panel.history').isVisible()).toBe(false);
    expect(Math.abs((await page.locator('.emss-if .side').boundingBox())!.width - side1)).toBeLessThanOrEqual(1);
    expect(Math.abs((await page.locator('.emss-if .data').boundingBox())!.height - data1)).toBeLessThanOrEqual(1);

    await page.click('#reset-layout');
    const defaults = async (): Promise<void> => {
      expect(await page.locator('[data-viewport]').count()).toBe(1);
      expect(await box(page, 1, 'heat').isChecked()).toBe(true);
      expect(await page.locator('#tab-history').getAttribute('aria-selected')).toBe('true');
      expect(Math.abs((await page.locator('.emss-if .side').boundingBox())!.width - side0)).toBeLessThanOrEqual(1);
      expect(Math.abs((await page.locator('.emss-if .data').boundingBox())!.height - data0)).toBeLessThanOrEqual(1);
    };
    await defaults();
    await page.reload({ waitUntil: 'load' });
    await loaded(page);
    await defaults();
    expect(app.errors).toEqual([]);
  });
});
