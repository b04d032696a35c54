// The production build as a user gets it from `npm run build` + `npm run preview`: it carries the
// Content-Security-Policy (self only, 'wasm-unsafe-eval' for the core, no inline script), runs under
// it without a single violation (core, workers, maps, emulator, driving), and has no debug hooks. It is
// installable and offline (vite-plugin-pwa): after one visit it reloads and drives the emulator with the
// network off and the server gone, and a new version waits for the user's Reload.
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build, preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CONTENT_SECURITY_POLICY } from '../../vite.config';
import { openApp, type AppPage } from './support/browser';
import { freePort } from './support/server';
import { until } from './support/wait';
import { readRecording } from '../../web/src/recording/reader';

const ROOT = fileURLToPath(new URL('../..', import.meta.url));
let outDir = '';
let server: PreviewServer | null = null;
let baseUrl = '';
let port = 0;
const config = { configFile: join(ROOT, 'vite.config.ts'), root: join(ROOT, 'web'), logLevel: 'warn' as const };

async function startPreview(): Promise<void> {
  server = await preview({ ...config, build: { outDir }, preview: { host: '127.0.0.1', port, strictPort: true } });
}

beforeAll(async () => {
  outDir = mkdtempSync(join(tmpdir(), 'emss-dist-'));
  // As `npm run build` does it: Vitest runs with NODE_ENV=test, which would make Vite build a
  // development bundle (debug hooks included).
  const nodeEnv = process.env.NODE_ENV;
  process.env.NODE_ENV = 'production';
  try {
    await build({ ...config, mode: 'production', build: { outDir, emptyOutDir: true } });
  } finally {
    process.env.NODE_ENV = nodeEnv;
  }
  port = await freePort();
  await startPreview();
  baseUrl = `http://127.0.0.1:${port}/`;
}, 180_000);

afterAll(async () => {
  await server?.close();
  if (outDir) rmSync(outDir, { recursive: true, force: true });
});

describe('the built app', () => {
  it('declares the policy in the page and in the preview headers, with no inline script', async () => {
    const html = readFileSync(join(outDir, 'index.html'), 'utf8');
    expect(html).toContain(`<meta http-equiv="Content-Security-Policy" content="${CONTENT_SECURITY_POLICY}" />`);
    expect(CONTENT_SECURITY_POLICY).toMatch(/script-src 'self' 'wasm-unsafe-eval'(;|$)/);
    expect(CONTENT_SECURITY_POLICY).not.toContain("'unsafe-eval'");
    expect(CONTENT_SECURITY_POLICY).not.toMatch(/https?:|\*/); // no third-party origin, no wildcard
    // Every <script> loads a file of this origin: none carries code inline.
    for (const tag of html.match(/<script\b[^>]*>[\s\S]*?<\/script>/g) ?? []) expect(tag).toMatch(/src="\/assets\/[^"]+"[^>]*><\/script>$/);
    const res = await fetch(baseUrl);
    expect(res.headers.get('content-security-policy')).toBe(CONTENT_SECURITY_POLICY);
  });

  it('runs the emulator and drives under the policy without a violation, and has no debug hooks', async () => {
    const app = await openApp('#/interface', {
      baseUrl,
      initScript: () => {
        const w = window as unknown as { __violations: string[] };
        w.__violations = [];
        document.addEventListener('securitypolicyviolation', (e) => w.__violations.push(`${e.violatedDirective} ${e.blockedURI}`));
        delete (window as unknown as { showSaveFilePicker?: unknown }).showSaveFilePicker; // the recording downloads
      },
    });
    try {
      await until(app.page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'connected');
      // A recording: the core worker's journal and the recording worker it starts, under the policy.
      await app.page.click('#record');
      await until(app.page, () => document.querySelector('#record-status')?.textContent?.startsWith('Recording:'));
      const x = async () => app.page.evaluate(() => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]));
      await until(app.page, () => /Tracked x/.test(document.querySelector('#readout')?.textContent ?? ''));
      const before = await x();
      await app.page.locator('body').click({ position: { x: 5, y: 5 } });
      await app.page.keyboard.down('ArrowUp');
      await until(app.page, (b) => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]) !== b, before);
      await app.page.keyboard.up('ArrowUp');
      expect(await x()).not.toBe(before);
      const download = app.page.waitForEvent('download', { timeout: 30_000 });
      await app.page.click('#record'); // Stop recording
      const file = join(mkdtempSync(join(tmpdir(), 'emss-rec-')), 'built.mcap');
      await (await download).saveAs(file);
      const rec = await readRecording(new Uint8Array(readFileSync(file)));
      expect(rec.complete).toBe(true);
      expect(rec.events.some((e) => e.kind === 'rx')).toBe(true);
      const hooks = await app.page.evaluate(() => ({ core: '__emss' in window, editors: '__emssEditors' in window }));
      expect(hooks).toEqual({ core: false, editors: false });
      expect(await app.page.evaluate(() => (window as unknown as { __violations: string[] }).__violations)).toEqual([]);
      expect(app.errors).toEqual([]);
      await app.screenshot('built-app-interface');
    } finally {
      await app.close();
    }
  });

  it('is installable: a manifest with icons, and a service worker precaching the WASM core and the maps', async () => {
    const html = readFileSync(join(outDir, 'index.html'), 'utf8');
    expect(html).toContain('<link rel="manifest" href="/manifest.webmanifest">');
    const manifest = (await (await fetch(`${baseUrl}manifest.webmanifest`)).json()) as { display: string; start_url: string; icons: { src: string; sizes: string }[] };
    expect(manifest.display).toBe('standalone');
    expect(manifest.icons.map((i) => i.sizes)).toEqual(expect.arrayContaining(['192x192', '512x512']));
    for (const icon of manifest.icons) expect((await fetch(baseUrl + icon.src)).status).toBe(200);
    const png = new Uint8Array(await (await fetch(`${baseUrl}icons/icon-512.png`)).arrayBuffer());
    expect([png[16], png[17], png[18], png[19], png[20], png[21], png[22], png[23]]).toEqual([0, 0, 2, 0, 0, 0, 2, 0]); // IHDR: 512 × 512
    const sw = readFileSync(join(outDir, 'sw.js'), 'utf8');
    for (const file of ['index.html', 'maps/index.json', 'maps/aws_small_house.png', 'maps/nav2_depot.png', 'maps/turtlebot3_world.png']) expect(sw).toContain(`"${file}"`);
    expect(sw).toMatch(/"assets\/emss_core_bg-[^"]+\.wasm"/);
    expect(sw).toMatch(/"assets\/core-worker-[^"]+\.js"/);
    expect(sw).toMatch(/"assets\/emulator-worker-[^"]+\.js"/);
    expect(sw).toMatch(/"assets\/recording-worker-[^"]+\.js"/);
    // registerType 'prompt': a new version waits; skipWaiting only on the page's message (the Reload button).
    expect(sw.match(/skipWaiting/g)).toHaveLength(1);
    expect(sw).toMatch(/"SKIP_WAITING"===\w+\.data\.type&&self\.skipWaiting\(\)/);
  });

  it('after one visit, loads and drives the emulator with the network off and the server gone', async () => {
    const app = await openWatched();
    try {
      await controlled(app);
      await until(app.page, () => document.querySelector('#pwa-offline-ready')?.textContent?.includes('without a network'));
      await app.context.setOffline(true);
      await server?.close();
      server = null;
      expect((await fetch(baseUrl).catch(() => null))?.status ?? 'refused').toBe('refused'); // nothing to load from
      await app.page.reload({ waitUntil: 'load' });
      expect(await app.page.evaluate(() => navigator.onLine)).toBe(false);
      await drives(app);
      // The Plots tab (uPlot) draws there too, under the policy.
      await app.page.click('#tab-plots');
      await until(app.page, () => !!document.querySelector('#plot-chart canvas') && /^[1-9]\d* samples/.test(document.querySelector('#plot-status')?.textContent ?? ''));
      expect(await app.page.evaluate(() => (window as unknown as { __violations: string[] }).__violations)).toEqual([]);
      expect(app.errors).toEqual([]);
      await app.screenshot('built-app-offline');
    } finally {
      await app.close();
      if (!server) await startPreview();
    }
  });

  it('a new version shows "update available" and waits for Reload instead of replacing the running app', async () => {
    const app = await openWatched();
    const swPath = join(outDir, 'sw.js');
    const original = readFileSync(swPath, 'utf8');
    try {
      await controlled(app);
      await until(app.page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'connected');
      // A new version deployed, as a new `npm run build` looks to the browser: index.html's revision in the
      // service worker's precache list changes (same length: the preview server keeps each file's size).
      const next = original.replace(/revision:"([0-9a-f]{32})"/, (_m, hex: string) => `revision:"${[...hex].reverse().join('')}"`);
      expect(next).not.toBe(original);
      writeFileSync(swPath, next);
      await app.page.evaluate(() => ((window as unknown as { __sameDocument: boolean }).__sameDocument = true));
      // The browser looks for a new service worker now and then (the app asks hourly): now.
      await app.page.evaluate(async () => void (await (await navigator.serviceWorker.getRegistration())?.update()));
      await until(app.page, () => document.querySelector('#pwa-update')?.textContent?.includes('new version'));
      // The new version waits; the running one keeps the page and the robot.
      expect(await app.page.evaluate(async () => !!(await navigator.serviceWorker.getRegistration())?.waiting)).toBe(true);
      await until(app.page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'connected');
      expect(await app.page.evaluate(() => (window as unknown as { __sameDocument?: boolean }).__sameDocument)).toBe(true); // not reloaded behind the user's back
      await Promise.all([app.page.waitForEvent('load'), app.page.click('#pwa-reload')]);
      await until(app.page, async () => {
        const r = await navigator.serviceWorker.getRegistration();
        return !!r?.active && !r.waiting && !!navigator.serviceWorker.controller;
      });
      expect(await app.page.locator('#pwa-update').count()).toBe(0);
      expect(await app.page.evaluate(() => (window as unknown as { __sameDocument?: boolean }).__sameDocument)).toBeUndefined(); // a fresh page
      await drives(app);
      expect(await app.page.evaluate(() => (window as unknown as { __violations: string[] }).__violations)).toEqual([]);
      expect(app.errors).toEqual([]);
    } finally {
      writeFileSync(swPath, original);
      await app.close();
    }
    // Headless Chromium takes about a minute over registration.update() here (the new script is fetched
    // at once): a generous limit so a loaded machine only makes it slower.
  }, 240_000);

  it('replays the bundled demo recording under the policy (zstd and @mcap/core in the worker)', async () => {
    const app = await openApp('#/replay?file=demo.mcap', {
      baseUrl,
      initScript: () => {
        const w = window as unknown as { __violations: string[] };
        w.__violations = [];
        document.addEventListener('securitypolicyviolation', (e) => w.__violations.push(`${e.violatedDirective} ${e.blockedURI}`));
      },
    });
    try {
      await until(app.page, () => /Replaying/.test(document.querySelector('#link-status')?.textContent ?? ''));
      await until(app.page, () => /Tracked x/.test(document.querySelector('#readout')?.textContent ?? ''));
      expect(await app.page.evaluate(() => (window as unknown as { __violations: string[] }).__violations)).toEqual([]);
      expect(app.errors).toEqual([]);
    } finally {
      await app.close();
    }
  });
});

/** The built app with CSP violations collected into `window.__violations`. */
async function openWatched(): Promise<AppPage> {
  expect(existsSync(join(outDir, 'sw.js'))).toBe(true);
  return openApp('#/interface', {
    baseUrl,
    initScript: () => {
      const w = window as unknown as { __violations: string[] };
      w.__violations = [];
      document.addEventListener('securitypolicyviolation', (e) => w.__violations.push(`${e.violatedDirective} ${e.blockedURI}`));
    },
  });
}

/** The service worker has installed (precached everything) and controls the page. */
async function controlled(app: AppPage): Promise<void> {
  await until(app.page, () => navigator.serviceWorker.controller?.state === 'activated');
}

/** Connected to the emulator, and the arrow key moves the tracked robot. */
async function drives(app: AppPage): Promise<void> {
  await until(app.page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'connected');
  const x = async () => app.page.evaluate(() => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]));
  await until(app.page, () => /Tracked x/.test(document.querySelector('#readout')?.textContent ?? ''));
  const before = await x();
  await app.page.locator('body').click({ position: { x: 5, y: 5 } });
  await app.page.keyboard.down('ArrowUp');
  await until(app.page, (b) => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]) !== b, before);
  await app.page.keyboard.up('ArrowUp');
  expect(await x()).not.toBe(before);
}
