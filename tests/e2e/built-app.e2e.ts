// The production build as a user gets it from `npm run build` + `npm run preview`: it carries the
// Content-Security-Policy (self only, 'wasm-unsafe-eval' for the core, no inline script), runs under
// it without a single violation (core, workers, maps, emulator, driving), and has no debug hooks.
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build, preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CONTENT_SECURITY_POLICY } from '../../vite.config';
import { openApp } from './support/browser';
import { freePort } from './support/server';
import { until } from './support/wait';

const ROOT = fileURLToPath(new URL('../..', import.meta.url));
let outDir = '';
let server: PreviewServer | null = null;
let baseUrl = '';

beforeAll(async () => {
  outDir = mkdtempSync(join(tmpdir(), 'emss-dist-'));
  const config = { configFile: join(ROOT, 'vite.config.ts'), root: join(ROOT, 'web'), logLevel: 'warn' as const };
  // As `npm run build` does it: Vitest runs with NODE_ENV=test, which would make Vite build a
  // development bundle (debug hooks included).
  const nodeEnv = process.env.NODE_ENV;
  process.env.NODE_ENV = 'production';
  try {
    await build({ ...config, mode: 'production', build: { outDir, emptyOutDir: true } });
  } finally {
    process.env.NODE_ENV = nodeEnv;
  }
  const port = await freePort();
  server = await preview({ ...config, build: { outDir }, preview: { host: '127.0.0.1', port, strictPort: true } });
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
      },
    });
    try {
      await until(app.page, () => document.querySelector('#link-status')?.getAttribute('data-state') === 'connected');
      const x = async () => app.page.evaluate(() => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]));
      await until(app.page, () => /Tracked x/.test(document.querySelector('#readout')?.textContent ?? ''));
      const before = await x();
      await app.page.locator('body').click({ position: { x: 5, y: 5 } });
      await app.page.keyboard.down('ArrowUp');
      await until(app.page, (b) => Number(/Tracked x (-?\d+)/.exec(document.querySelector('#readout')?.textContent ?? '')?.[1]) !== b, before);
      await app.page.keyboard.up('ArrowUp');
      expect(await x()).not.toBe(before);
      const hooks = await app.page.evaluate(() => ({ core: '__emss' in window, editors: '__emssEditors' in window }));
      expect(hooks).toEqual({ core: false, editors: false });
      expect(await app.page.evaluate(() => (window as unknown as { __violations: string[] }).__violations)).toEqual([]);
      expect(app.errors).toEqual([]);
      await app.screenshot('built-app-interface');
    } finally {
      await app.close();
    }
  });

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
