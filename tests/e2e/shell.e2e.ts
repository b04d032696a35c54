// The app shell in a real Chromium: it starts without errors, routes by hash, and a core that fails
// to load is reported in the page rather than leaving it blank.
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

describe('app shell', () => {
  it('opens on the Interface page by default and lists every page in the toolbar', async () => {
    app = await openApp('');
    const { page } = app;
    await page.waitForSelector('section.page[data-route="/interface"]:not([hidden])');
    expect(new URL(page.url()).hash).toBe('#/interface');
    const links = await page.$$eval('#nav a', (as) => as.map((a) => a.getAttribute('href')));
    expect(links).toContain('#/interface');
    expect(links).toContain('#/spline-lab');
    expect(await page.textContent('#nav a.active')).toBe('Interface');
    expect(app.errors).toEqual([]);
  });

  it('switches pages by hash and keeps the first page mounted while hidden', async () => {
    app = await openApp('#/interface');
    const { page } = app;
    await page.waitForSelector('section.page[data-route="/interface"]:not([hidden])');
    await page.click('#nav a[href="#/spline-lab"]');
    await page.waitForSelector('section.page[data-route="/spline-lab"]:not([hidden])');
    expect(await page.$eval('section.page[data-route="/interface"]', (s) => (s as HTMLElement).hidden)).toBe(true);
    expect(await page.title()).toContain('Spline Lab');
    await page.waitForSelector('.floor-canvas');
    await page.goBack();
    await page.waitForSelector('section.page[data-route="/interface"]:not([hidden])');
    expect(await page.$$eval('section.page', (s) => s.length)).toBe(2);
    // Back on the lab: the same (not a re-mounted) page, its canvas sized to the page again.
    await page.goForward();
    await page.waitForSelector('section.page[data-route="/spline-lab"]:not([hidden])');
    expect(await page.$$eval('.floor-canvas', (c) => c.length)).toBe(1);
    await page.waitForFunction(() => (document.querySelector('.floor-canvas') as HTMLCanvasElement).width > 300);
  });

  it('sends an unknown route to the default page', async () => {
    app = await openApp('#/no-such-page');
    await app.page.waitForSelector('section.page[data-route="/interface"]:not([hidden])');
    expect(new URL(app.page.url()).hash).toBe('#/interface');
  });

  it('shows a clear message in the page when the WASM core cannot be fetched', async () => {
    app = await openApp('#/spline-lab', {
      beforeGoto: (page) => page.route('**/*.wasm', (r) => r.abort('failed')),
      ignoreErrors: [/.*/], // the failure is the point of this test; it is logged on purpose
    });
    const panel = await app.page.waitForSelector('section.page[data-route="/spline-lab"] .error-panel', { timeout: 20_000 });
    const text = (await panel.textContent()) ?? '';
    expect(text).toMatch(/emss core \(WebAssembly\) did not load/);
    expect(text).toMatch(/failed to load/);
    expect(text).toMatch(/npm start/);
    await app.screenshot('shell-wasm-load-failure');
  });
});
