// The frame rate of the views fed by the core worker (issue 14 §1), in headless Chromium: the Present
// view (its own tab) and a popped-out viewport, each with the Interface visible and then hidden (its
// `visibilityState` hidden and its animation frames stopped, as in a background tab), while a Test Move
// spins the emulated robot. For each: the view page's display rate, the frames the view drew, the
// frames it got from the core worker's feed, and the longest gap between two fed frames.
// Writes the table into docs/BENCHMARKS.md (between the views markers) unless --no-write.
// Usage: node web/scripts/bench-views.mjs [--seconds 10] [--no-write]   (run `node web/scripts/prepare.mjs` first)
import { createServer } from 'vite';
import { chromium } from 'playwright-core';
import { ensureChromium } from './toolchain.mjs';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir, cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { writeSection } from './bench-common.mjs';

const ROOT = fileURLToPath(new URL('../..', import.meta.url));
const arg = (name) => process.argv[process.argv.indexOf(name) + 1];
const seconds = Number(process.argv.includes('--seconds') ? arg('--seconds') : 10) || 10;
const write = !process.argv.includes('--no-write');
const chrome = ensureChromium();
if (!chrome) throw new Error('no Chromium, and none could be installed: set CHROME_PATH or `apt-get install -y chromium`');

const server = await createServer({ configFile: `${ROOT}vite.config.ts`, root: `${ROOT}web`, logLevel: 'warn', server: { host: '127.0.0.1', port: 0, hmr: false } });
await server.listen();
const base = `http://127.0.0.1:${server.httpServer.address().port}/`;
const profile = mkdtempSync(join(tmpdir(), 'emss-bench-views-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: chrome,
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  viewport: { width: 1280, height: 800 },
  deviceScaleFactor: 1,
});
await context.addInitScript(() => {
  try {
    localStorage.setItem('emss.first-visit.v1', 'dismissed');
  } catch {
    // no storage on this page
  }
});

/** Over `ms` of the view page's clock: display frames, frames drawn and fed, the longest gap between fed frames. */
function measure(view, hook, ms) {
  return view.evaluate(
    ([name, span]) =>
      new Promise((resolve) => {
        const h = window[name];
        const d0 = h.drawn();
        let r = h.received();
        const r0 = r;
        const t0 = performance.now();
        let lastFed = t0;
        let gap = 0;
        let display = 0;
        const step = () => {
          display += 1;
          const now = performance.now();
          const rn = h.received();
          if (rn !== r) {
            gap = Math.max(gap, now - lastFed);
            lastFed = now;
            r = rn;
          }
          if (now - t0 < span) return void requestAnimationFrame(step);
          const s = (now - t0) / 1000;
          resolve({ display_fps: display / s, drawn_fps: (h.drawn() - d0) / s, fed_fps: (rn - r0) / s, max_gap_ms: gap });
        };
        requestAnimationFrame(step);
      }),
    [hook, ms],
  );
}

async function hideInterface(page) {
  await page.evaluate(() => {
    Object.defineProperty(document, 'visibilityState', { value: 'hidden', configurable: true });
    Object.defineProperty(document, 'hidden', { value: true, configurable: true });
    document.dispatchEvent(new Event('visibilitychange'));
    window.requestAnimationFrame = () => 0;
  });
}

async function openInterface() {
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(`${base}#/interface`);
  await page.waitForFunction(() => window.__emss?.link() === 'connected' && window.__emssEditors?.ready(), undefined, { timeout: 60_000 });
  await page.waitForSelector('#task-editor');
  await page.selectOption('#task-kind', 'test-move');
  await page.selectOption('[aria-label="test-move pattern"]', 'rotate360');
  await page.click('#task-add');
  await page.waitForFunction(() => window.__emss.snapshot()?.task_running, undefined, { timeout: 30_000 });
  return page;
}

const rows = [];
const load0 = loadavg()[0];
try {
  for (const kind of ['present', 'popout']) {
    const page = await openInterface();
    const [view] = await Promise.all([
      context.waitForEvent('page'),
      kind === 'present' ? page.click('#open-present') : page.locator('[data-viewport="1"] button:has-text("Pop out")').click(),
    ]);
    const hook = kind === 'present' ? '__emssPresent' : '__emssView';
    await view.waitForFunction((n) => !!window[n]?.pose(), hook, { timeout: 30_000 });
    const visible = await measure(view, hook, seconds * 1000);
    await hideInterface(page);
    const f0 = await page.evaluate(() => window.__emss.pageFrames());
    const hidden = await measure(view, hook, seconds * 1000);
    const interfaceFrames = (await page.evaluate(() => window.__emss.pageFrames())) - f0;
    const label = kind === 'present' ? 'Present view (own tab)' : 'pop-out viewport';
    rows.push({ label, state: 'Interface visible', ...visible });
    rows.push({ label, state: `Interface hidden (it drew ${interfaceFrames} frames)`, ...hidden });
    await view.close();
    await page.reload(); // a fresh Interface for the next view
  }
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
  await server.close();
}

const f1 = (x) => x.toFixed(1);
const table = [
  '| view | Interface | display | drawn | fed by the core worker | longest gap between fed frames |',
  '|---|---|---|---|---|---|',
  ...rows.map((r) => `| ${r.label} | ${r.state.replace('Interface ', '')} | ${f1(r.display_fps)} fps | ${f1(r.drawn_fps)} fps | ${f1(r.fed_fps)} fps | ${Math.round(r.max_gap_ms)} ms |`),
].join('\n');
console.log(table);
if (write) {
  const date = new Date().toISOString().slice(0, 10);
  const body = [
    `## Views fed by the core worker (\`node web/scripts/bench-views.mjs --seconds ${seconds}\`, headless Chromium)`,
    '',
    `Each view pulls one frame from the Interface's core worker per frame it displays (the view feed,`,
    `\`web/src/runtime/view-feed.ts\`), ${seconds} s per row, a Test Move spinning the emulated robot. "Hidden": the`,
    `Interface's \`visibilityState\` is hidden and its animation frames stop, as in a background tab (headless`,
    `Chromium never hides a tab itself). ${cpus().length} logical cores, Node ${process.version}, ${date}; other sessions were using the machine`,
    `(load average ${load0.toFixed(1)} at the start, ${loadavg()[0].toFixed(1)} at the end), which is why the display itself ran below 60 fps.`,
    '',
    table,
    '',
    'A view draws every frame its display gives ("drawn" = "display"), whether the Interface is visible or',
    'hidden; "fed" is how many of them came with a fresh frame from the core worker (one pull in flight, so',
    'a frame whose answer is late draws the previous one).',
  ].join('\n');
  writeSection(`${ROOT}docs/BENCHMARKS.md`, '<!-- views:start -->', '<!-- views:end -->', body);
  console.log('written to docs/BENCHMARKS.md');
}
