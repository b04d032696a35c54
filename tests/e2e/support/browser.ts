// Shared e2e helpers: a headless system Chromium (playwright-core, never a downloaded browser) with a
// fresh profile, the app opened at a route, console errors collected, screenshots and canvas pixels.
//
//   const app = await openApp('#/spline-lab');
//   … app.page.mouse.click(…); const px = await app.canvasPixels('.floor-canvas'); …
//   await app.screenshot('spline-lab');          // → artifacts/e2e/spline-lab.png
//   expect(app.errors).toEqual([]);
//   await app.close();
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type BrowserContext, type Page } from 'playwright-core';
import { inject } from 'vitest';

export const ARTIFACTS_DIR = fileURLToPath(new URL('../../../artifacts/e2e/', import.meta.url));

/** The flags the project's Chromium needs offline: no sandbox (root in CI), no GPU, no phoning home. */
export const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** CHROME_PATH when set (a wrong one is an error, not a silent fallback), else the system Chromium. */
export function chromiumPath(): string {
  const env = process.env.CHROME_PATH;
  if (env) {
    if (!existsSync(env)) throw new Error(`CHROME_PATH is ${env}, which does not exist`);
    return env;
  }
  const found = ['/usr/bin/chromium', '/usr/bin/chromium-browser', '/usr/bin/google-chrome'].find((p) => existsSync(p));
  if (!found) throw new Error('no Chromium found: set CHROME_PATH or install it (`apt-get install -y chromium`)');
  return found;
}

export interface OpenOptions {
  /** CSS px; the default is a laptop screen. deviceScaleFactor is 1 so canvas pixels = CSS px. */
  viewport?: { width: number; height: number };
  /** Runs in every page before the app's scripts (e.g. a fake `navigator.serial`). */
  initScript?: string | (() => void);
  /** Called after the page exists and before navigation (e.g. `page.route(...)` to break the .wasm). */
  beforeGoto?: (page: Page) => Promise<unknown>;
  /** Console errors matching one of these are expected and not collected. */
  ignoreErrors?: RegExp[];
  /** Another server than the suite's dev server (e.g. a preview of the built app), ending with `/`. */
  baseUrl?: string;
  /** Show the first-visit overlay (web/src/ui/interface/first-visit.ts). Off by default: every other
   * test starts as a returning user, so the overlay's card never covers what a test clicks. */
  firstVisit?: boolean;
  /** Extra Chromium flags for this test (e.g. the fake camera's). */
  args?: string[];
}

/** The first-visit overlay's localStorage key and value (first-visit.ts), set before the app runs. */
export const FIRST_VISIT_SEEN: [string, string] = ['emss.first-visit.v1', 'dismissed'];

export interface CanvasPixels {
  width: number;
  height: number;
  /** RGBA, row-major, 4 bytes per pixel. */
  data: Uint8ClampedArray;
}

export interface AppPage {
  readonly page: Page;
  readonly context: BrowserContext;
  /** Console errors and uncaught page errors seen so far, as text. */
  readonly errors: string[];
  /** Navigates to a route of the app under test, e.g. `#/spline-lab`, and waits for the load event. */
  goto(route: string): Promise<void>;
  /** Saves a full-page PNG to artifacts/e2e/<name>.png and returns its path. */
  screenshot(name: string): Promise<string>;
  /** The backing-store pixels of the first canvas matching `selector`. */
  canvasPixels(selector: string): Promise<CanvasPixels>;
  close(): Promise<void>;
}

/** The app's URL for a route: the server from tests/e2e/support/server.ts plus the hash. */
export function appUrl(route = '', baseUrl?: string): string {
  const base = baseUrl ?? inject('baseUrl');
  if (!base) throw new Error("inject('baseUrl') is empty: run e2e tests with vitest.e2e.config.ts (its globalSetup starts the server)");
  return base + (route.startsWith('#') || route === '' ? route : `#${route.startsWith('/') ? route : `/${route}`}`);
}

/** Launches a fresh Chromium (new temporary profile) and opens the app at `route`. */
export async function openApp(route: string, options: OpenOptions = {}): Promise<AppPage> {
  const profile = mkdtempSync(join(tmpdir(), 'emss-e2e-'));
  let context: BrowserContext;
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: chromiumPath(),
      headless: true,
      args: [...CHROMIUM_ARGS, ...(options.args ?? [])],
      viewport: options.viewport ?? { width: 1280, height: 800 },
      deviceScaleFactor: 1,
    });
  } catch (e) {
    rmSync(profile, { recursive: true, force: true });
    throw e;
  }
  const page = context.pages()[0] ?? (await context.newPage());
  const errors: string[] = [];
  const ignored = (text: string): boolean => (options.ignoreErrors ?? []).some((re) => re.test(text));
  page.on('console', (m) => {
    if (m.type() === 'error' && !ignored(m.text())) errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => {
    if (!ignored(e.message)) errors.push(`pageerror: ${e.message}`);
  });
  if (!options.firstVisit) {
    await context.addInitScript(([k, v]) => {
      try {
        localStorage.setItem(k, v);
      } catch {
        // a page without storage (about:blank, data:) has no overlay either
      }
    }, FIRST_VISIT_SEEN);
  }
  if (options.initScript) await page.addInitScript(options.initScript);
  if (options.beforeGoto) await options.beforeGoto(page);

  const app: AppPage = {
    page,
    context,
    errors,
    async goto(r) {
      await page.goto(appUrl(r, options.baseUrl), { waitUntil: 'load' });
    },
    async screenshot(name) {
      mkdirSync(ARTIFACTS_DIR, { recursive: true });
      const path = join(ARTIFACTS_DIR, `${name.replace(/[^a-zA-Z0-9._-]/g, '_')}.png`);
      await page.screenshot({ path, fullPage: true });
      return path;
    },
    async canvasPixels(selector) {
      const { width, height, base64 } = await page.$eval(selector, (el) => {
        const c = el as HTMLCanvasElement;
        const ctx = c.getContext('2d');
        if (!ctx) throw new Error('canvas has no 2-D context');
        const bytes = ctx.getImageData(0, 0, c.width, c.height).data;
        // Base64 in chunks: a JSON array of millions of numbers would be slow to pass back.
        let bin = '';
        for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
        return { width: c.width, height: c.height, base64: btoa(bin) };
      });
      return { width, height, data: new Uint8ClampedArray(Buffer.from(base64, 'base64')) };
    },
    async close() {
      await context.close().catch(() => {});
      rmSync(profile, { recursive: true, force: true });
    },
  };
  await app.goto(route);
  return app;
}

/** RGBA of one pixel. */
export function pixelAt(p: CanvasPixels, x: number, y: number): [number, number, number, number] {
  const i = (Math.round(y) * p.width + Math.round(x)) * 4;
  return [p.data[i]!, p.data[i + 1]!, p.data[i + 2]!, p.data[i + 3]!];
}

/** '#4cc9f0' → [76, 201, 240]. */
export function hexRgb(hex: string): [number, number, number] {
  const n = Number.parseInt(hex.replace('#', ''), 16);
  return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
}

/** Whether the pixel is within `tolerance` (max channel difference) of the colour (anti-aliasing). */
export function isColour(p: CanvasPixels, x: number, y: number, rgb: [number, number, number], tolerance = 40): boolean {
  const [r, g, b] = pixelAt(p, x, y);
  return Math.abs(r - rgb[0]) <= tolerance && Math.abs(g - rgb[1]) <= tolerance && Math.abs(b - rgb[2]) <= tolerance;
}

/** Whether any pixel within `radius` px of (x, y) has the colour: robust to 1-px rounding of lines. */
export function colourNear(p: CanvasPixels, x: number, y: number, rgb: [number, number, number], radius = 2, tolerance = 40): boolean {
  for (let dy = -radius; dy <= radius; dy++) {
    for (let dx = -radius; dx <= radius; dx++) {
      const px = Math.round(x) + dx;
      const py = Math.round(y) + dy;
      if (px >= 0 && py >= 0 && px < p.width && py < p.height && isColour(p, px, py, rgb, tolerance)) return true;
    }
  }
  return false;
}

/** Number of pixels that differ between two same-sized canvases. */
export function changedPixels(a: CanvasPixels, b: CanvasPixels): number {
  if (a.width !== b.width || a.height !== b.height) throw new Error(`canvas sizes differ: ${a.width}×${a.height} vs ${b.width}×${b.height}`);
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (a.data[i] !== b.data[i] || a.data[i + 1] !== b.data[i + 1] || a.data[i + 2] !== b.data[i + 2]) n++;
  }
  return n;
}
