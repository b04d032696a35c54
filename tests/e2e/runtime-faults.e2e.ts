// The core worker failing, in Chromium (docs/RELIABILITY.md): a Rust panic inside the WASM Core (the
// worker's test-only 'test-panic' message, development builds and tests only) ends the link with the
// panic's own message on the page — not a bare "unreachable" — and Connect works again with a fresh core.
// That the stop reaches the robot at once is checked in Node against the real WASM
// (tests/integration/runtime-faults-wasm.test.ts), where the emulated robot's wheels can be read.
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { until, WAIT_MS } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

describe('the core worker failing', () => {
  it('a Rust panic in the core: the page says what panicked, and Connect works again', async () => {
    app = await openApp('#/interface?map=aws_small_house');
    const { page } = app;
    await until(page, () => (window as any).__emss?.link() === 'connected');
    await until(page, () => !!(window as any).__emss.snapshot()?.pose);
    await page.evaluate(() => (window as any).__emss.drive(0, 1));
    await until(page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 50);
    const t0 = await page.evaluate(() => performance.now());
    await page.evaluate(() => (window as any).__emss.sendRaw({ type: 'test-panic', message: 'injected by runtime-faults.e2e' }));
    await until(page, () => /panicked/.test(document.querySelector('#link-status')?.textContent ?? ''));
    const ms = (await page.evaluate(() => performance.now())) - t0;
    console.log(`core panic in Chromium → the page says so after ${ms.toFixed(0)} ms`);
    const status = (await page.textContent('#link-status')) ?? '';
    expect(status).toMatch(/^The core panicked: panicked at .*panic\.rs:\d+:\d+:\s*injected by runtime-faults\.e2e\./);
    expect(status).toMatch(/The robot was sent a stop and the port was closed/);
    expect(status).not.toMatch(/unreachable/);
    expect(await page.getAttribute('#link-status', 'data-state')).toBe('error');
    expect(await page.isEnabled('#connect')).toBe(true);
    await page.click('#connect');
    await until(page, () => (window as any).__emss.link() === 'connected', undefined, WAIT_MS);
    expect(app.errors).toEqual([]);
  });

  it('an exception that escapes the loop in the worker: stop, port closed, the page says what failed', async () => {
    // The core worker's module gets a test-only handler that throws outside any of the loop's own calls.
    const inject =
      "self.addEventListener('message', (e) => { if (e.data && e.data.type === 'test-throw') setTimeout(() => { throw new TypeError('injected by runtime-faults.e2e'); }); });\n";
    app = await openApp('#/interface?map=aws_small_house', {
      beforeGoto: (page) =>
        page.route('**/src/runtime/core-worker.ts*', async (route) => {
          const res = await route.fetch();
          await route.fulfill({ response: res, body: inject + (await res.text()) });
        }),
    });
    const { page } = app;
    await until(page, () => (window as any).__emss?.link() === 'connected');
    await page.evaluate(() => (window as any).__emss.sendRaw({ type: 'test-throw' }));
    await until(page, () => /injected by runtime-faults/.test(document.querySelector('#link-status')?.textContent ?? ''));
    const status = (await page.textContent('#link-status')) ?? '';
    expect(status).toMatch(/^The core failed: TypeError: injected by runtime-faults\.e2e\. The robot was sent a stop and the port was closed/);
    await page.click('#connect');
    await until(page, () => (window as any).__emss.link() === 'connected', undefined, WAIT_MS);
  });
});
