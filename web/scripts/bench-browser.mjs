// Browser measurements of the Interface in headless Chromium (issue 4 §8):
//  1. the Core's tick time inside WASM (median, p99) while the emulator streams, as timed by the core
//     worker around each `tick` (the Rust call only, not the message passing);
//  2. the viewport's frame time with a 10 m × 10 m heat map at 10 mm per cell (1000 × 1000 cells in
//     64-cell tiles), fitted whole and zoomed in, at 1280 × 800 CSS px — once as the JS submission time
//     and once including rasterisation (a 1-pixel read-back forces the canvas to draw);
//  3. the Plots panel's cost per frame at the stream's 66 frames per second with six signals: each frame
//     takes one sample (the real snapshot path) and draws (uPlot, raster forced), the ring already full
//     with 30 min of samples, for the 10 s, 1 min and 30 min windows.
// Usage: node web/scripts/bench-browser.mjs [--seconds 10]   (run `node web/scripts/prepare.mjs` first)
import { createServer } from 'vite';
import { chromium } from 'playwright-core';
import { ensureChromium } from './toolchain.mjs';
import { fileURLToPath } from 'node:url';

const ROOT = fileURLToPath(new URL('../..', import.meta.url));
const seconds = Number(process.argv[process.argv.indexOf('--seconds') + 1]) || 10;
const chrome = ensureChromium();
if (!chrome) throw new Error('no Chromium, and none could be installed: set CHROME_PATH or `apt-get install -y chromium`');

const server = await createServer({
  configFile: `${ROOT}vite.config.ts`,
  root: `${ROOT}web`,
  logLevel: 'warn',
  // Cross-origin isolation only for this run: it gives performance.now() 5 µs resolution instead of
  // 100 µs, which a sub-millisecond tick needs.
  server: {
    host: '127.0.0.1',
    port: 0,
    hmr: false,
    headers: { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' },
  },
});
await server.listen();
const addr = server.httpServer.address();
const base = `http://127.0.0.1:${addr.port}/`;
const browser = await chromium.launch({
  executablePath: chrome,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

const pct = (xs, p) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor((p / 100) * s.length))];
};
const fmt = (x) => (x < 0.1 ? x.toFixed(4) : x.toFixed(3));

try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  page.on('pageerror', (e) => console.error('page error:', e.message));
  await page.goto(`${base}#/interface?map=aws_small_house`);
  await page.waitForFunction(() => window.__emss?.link() === 'connected', undefined, { timeout: 60_000 });

  // 1. Tick time with the emulator streaming, the robot driving a slow curve.
  await page.evaluate(() => {
    const w = window;
    w.__drive = setInterval(() => w.__emss.drive?.(0, 0.5), 100); // straight down the 7.8 m free run: streaming, tracking and heat all work
  });
  await page.waitForTimeout(seconds * 1000);
  const stats = await page.evaluate(() => window.__emss.stats());
  const isolated = await page.evaluate(() => self.crossOriginIsolated);
  const ticks = stats.recent_ms;
  const frames = stats.recent_frame_ms;
  const snap = await page.evaluate(() => window.__emss.snapshot());
  console.log(`core in WASM (core worker, emulator worker streaming; timer resolution ${isolated ? '5 µs' : '100 µs'}; robot ${snap.mode}, ${snap.frames} frames, heat v${snap.heat_version}):`);
  console.log(`  tick():                 median ${fmt(pct(ticks, 50))} ms   p99 ${fmt(pct(ticks, 99))} ms   max ${fmt(Math.max(...ticks))} ms  (${ticks.length} of ${stats.ticks} ticks)`);
  console.log(`  per chunk (parse+tick): median ${fmt(pct(frames, 50))} ms   p99 ${fmt(pct(frames, 99))} ms   max ${fmt(Math.max(...frames))} ms  (${frames.length} chunks)`);

  // 2. Viewport frame time with a full 10 m × 10 m heat map at 10 mm per cell.
  const result = await page.evaluate(async () => {
    const w = window;
    w.__emss.pauseDrawing(true);
    const heat = w.__emss.heat();
    const cells = 64;
    const tiles = [];
    for (let row = 0; row < Math.ceil(1000 / cells); row++) {
      for (let col = 0; col < Math.ceil(1000 / cells); col++) {
        const rgba = new Uint8ClampedArray(cells * cells * 4);
        for (let i = 0; i < cells * cells; i++) {
          const hot = (i * 7 + row * 13 + col * 3) % 11 === 0;
          rgba.set(hot ? [239, 71, 111, 200] : [128, 237, 153, 120], i * 4);
        }
        tiles.push({ col, row, rgba });
      }
    }
    heat.apply({ version: 1e9, cell_mm: 10, tile_cells: cells, tiles });
    const vp = w.__emss.viewports()[0];
    const run = (label, setup) => {
      setup();
      const submit = [];
      const full = [];
      const ctx = vp.canvas.getContext('2d');
      for (let i = 0; i < 120; i++) {
        const t0 = performance.now();
        vp.frame();
        const t1 = performance.now();
        ctx.getImageData(0, 0, 1, 1); // forces the raster of everything drawn
        const t2 = performance.now();
        submit.push(t1 - t0);
        full.push(t2 - t0);
      }
      return { label, submit, full, tiles: heat.tiles.size };
    };
    vp.following = false;
    const out = [
      run('10 m × 10 m heat map fitted whole', () => {
        vp.camera = { ...vp.camera, cx_mm: 5000, cy_mm: 5000, px_per_mm: Math.min(vp.camera.width_px, vp.camera.height_px) / 10500 };
      }),
      run('zoomed in (1 px = 10 mm cell ×2)', () => {
        vp.camera = { ...vp.camera, cx_mm: 5000, cy_mm: 5000, px_per_mm: 0.2 };
      }),
    ];
    w.__emss.pauseDrawing(false);
    return { out, size: [vp.camera.width_px, vp.camera.height_px] };
  });
  console.log(`viewport frame time (${result.size[0]}×${result.size[1]} CSS px canvas, ${result.out[0].tiles} heat tiles of 64×64 cells):`);
  for (const r of result.out) {
    console.log(`  ${r.label}: draw calls median ${fmt(pct(r.submit, 50))} ms p99 ${fmt(pct(r.submit, 99))} ms; ` +
      `with raster median ${fmt(pct(r.full, 50))} ms p99 ${fmt(pct(r.full, 99))} ms`);
  }

  // 3. The Plots panel: six signals, 30 min in the ring, one sample and one draw per frame.
  await page.click('#tab-plots');
  const template = await page.evaluate(() => window.__emss.snapshot());
  await page.click('#disconnect'); // no live samples with another clock in between
  await page.waitForFunction(() => window.__emss.link() !== 'connected');
  const plot = await page.evaluate(async (snap) => {
    const panel = window.__emss.plots();
    const six = ['voltage_mv', 'current_ma', 'distance_mm', 'tracked.speed_mm_s', 'tracked.heading_deg', 'battery.percent'];
    let frame = snap.frames + 1;
    let t = snap.time_ms + 1000;
    const next = () => {
      const s = structuredClone(snap);
      s.frames = frame++;
      s.time_ms = t;
      t += 15;
      s.pose = { x_mm: 1000 + Math.sin(frame / 300) * 800, y_mm: 1000, heading_deg: (frame / 10) % 360 - 180 };
      s.sensors.voltage_mv = 15000 + (frame % 700);
      s.sensors.current_ma = -1000 + ((frame * 7) % 300);
      if (s.battery) s.battery.percent = 80 - frame / 1e4;
      return s;
    };
    panel.store.clear();
    for (let i = 0; i < panel.store.capacity; i++) panel.add(next()); // 30 min at 66.7 Hz
    for (const k of panel.signals()) panel.setSignal(k, false);
    for (const k of six) panel.setSignal(k, true);
    const canvas = () => document.querySelector('#plot-chart canvas');
    const out = [];
    for (const window_ms of [10_000, 60_000, 1_800_000]) {
      panel.setWindow(window_ms);
      panel.render(true); // the chart for this window, built once
      const per = [];
      const drawn = [];
      let draws = 0;
      for (let i = 0; i < 660; i++) { // 10 s of frames
        const t0 = performance.now();
        panel.add(next());
        const drew = panel.render(true);
        canvas().getContext('2d').getImageData(0, 0, 1, 1); // the raster of what was drawn
        per.push(performance.now() - t0);
        if (drew) {
          draws++;
          drawn.push(per[per.length - 1]);
        }
      }
      out.push({ window_ms, per, drawn, draws, samples: panel.store.length, signals: panel.signals().length, width: document.querySelector('#plot-chart').clientWidth });
    }
    return out;
  }, template);
  console.log(`Plots panel per frame (one sample + draw, raster forced; ${plot[0].signals} signals, ring full: ${plot[0].samples} samples = 30 min at 66.7 Hz; chart box ${plot[0].width} CSS px wide):`);
  for (const r of plot) {
    const mean = r.per.reduce((a, b) => a + b, 0) / r.per.length;
    console.log(`  window ${r.window_ms / 1000} s: mean ${fmt(mean)} ms  median ${fmt(pct(r.per, 50))} ms  p99 ${fmt(pct(r.per, 99))} ms  max ${fmt(Math.max(...r.per))} ms  (${r.draws} redraws in ${r.per.length} frames, ${r.per.filter((x) => x > 2).length} frames over 2 ms; a redraw: median ${fmt(pct(r.drawn, 50))} ms)`);
  }
} finally {
  await browser.close();
  await server.close();
}
