// The map and task file bindings through their TypeScript facades with the real WASM core in Node: a
// robot map made by a real Core against the real Emulator comes out as map_server PGM + YAML whose
// walls lie where the room's are (read back the map_server way, y up), a hand-made PGM + YAML floor
// plan comes in with its frame intact, bad files are refused by name, and task files are checked by
// the registry itself.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { floorPlanFromFiles, heatMapPng, robotMapFiles, robotMapPng } from '../../web/src/core/map-files';
import { taskCheck } from '../../web/src/core/tasks';
import { coreFrom, emulatorFrom } from '../../web/src/core/robot';
import { decode as decodePng, encode as encodePng } from 'fast-png';
import { parseTaskFile, taskFileText, TaskFileError } from '../../web/src/ui/editors/task-file';

let wasm: Wasm;
beforeAll(async () => {
  wasm = await loadWasmInNode();
});

const enc = new TextEncoder();
const YAML = 'image: l.pgm\nresolution: 0.05\norigin: [-2.0, 1.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n';

/** A 6 × 4 px L: column 1 (rows 0–3) and row 3 (columns 1–5) black, the rest white, one unknown grey. */
function lPgm(): Uint8Array {
  const px: number[] = [];
  for (let r = 0; r < 4; r++) for (let c = 0; c < 6; c++) px.push(c === 1 || (r === 3 && c >= 1) ? 0 : r === 0 && c === 5 ? 205 : 254);
  const head = enc.encode('P5\n6 4\n255\n');
  const out = new Uint8Array(head.length + px.length);
  out.set(head);
  out.set(px, head.length);
  return out;
}

const wallAt = (plan: { rgba: Uint8Array; width_px: number }, c: number, r: number): boolean => plan.rgba[(r * plan.width_px + c) * 4 + 3] === 255;

function pgmPixels(pgm: Uint8Array): { w: number; h: number; px: Uint8Array } {
  const text = new TextDecoder('latin1').decode(pgm.subarray(0, 40));
  const tokens = text.split('\n').filter((l) => !l.startsWith('#')).join(' ').trim().split(/\s+/);
  const [magic, w, h, max] = tokens;
  expect(magic).toBe('P5');
  expect(max).toBe('255');
  const n = Number(w) * Number(h);
  return { w: Number(w), h: Number(h), px: pgm.subarray(pgm.length - n) };
}

describe('map files through the core', () => {
  it('reads a map_server PGM + YAML floor plan with its image found by name, in the image frame', async () => {
    const plan = await floorPlanFromFiles(wasm, YAML, [{ name: 'notes.txt', bytes: enc.encode('x') }, { name: 'l.pgm', bytes: lPgm() }]);
    expect([plan.width_px, plan.height_px, plan.mm_per_px]).toEqual([6, 4, 50]);
    expect(plan.origin).toEqual([-2, 1, 0]);
    expect(wallAt(plan, 1, 0)).toBe(true); // the L's top
    expect(wallAt(plan, 5, 3)).toBe(true); // its foot's end, bottom right
    expect(wallAt(plan, 0, 3)).toBe(false);
    expect(wallAt(plan, 5, 0)).toBe(true); // unknown is wall for the emulator
    expect(wallAt(plan, 3, 1)).toBe(false);
  });

  it("reads a PNG the YAML names with map_server's channel rules (alpha averaged in, in trinary mode)", async () => {
    const rgba = new Uint8Array([0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 0]);
    const yaml = YAML.replace('l.pgm', 'a.png');
    const withAlpha = await floorPlanFromFiles(wasm, yaml, [{ name: 'a.png', bytes: encodePng({ width: 3, height: 1, data: rgba, channels: 4, depth: 8 }) }]);
    // Opaque black occupied, opaque white free, transparent white (765 + 0) / 4 → occ 0.25: unknown = wall.
    expect([0, 1, 2].map((c) => wallAt(withAlpha, c, 0))).toEqual([true, false, true]);
    const grey = await floorPlanFromFiles(wasm, yaml, [{ name: 'a.png', bytes: encodePng({ width: 3, height: 1, data: new Uint8Array([0, 254, 205]), channels: 1, depth: 8 }) }]);
    expect([0, 1, 2].map((c) => wallAt(grey, c, 0))).toEqual([true, false, true]);
    await expect(floorPlanFromFiles(wasm, yaml, [{ name: 'a.png', bytes: new Uint8Array([0x89, 0x50, 0x4e, 0x47, 1, 2]) }])).rejects.toThrow('a.png is not a readable PNG');
  });

  it('refuses bad files naming the value and what is allowed', async () => {
    const f = [{ name: 'l.pgm', bytes: lPgm() }];
    await expect(floorPlanFromFiles(wasm, YAML, [])).rejects.toThrow('the map YAML names the image "l.pgm", which is not among the files given (none)');
    await expect(floorPlanFromFiles(wasm, YAML.replace('0.05', '-1'), f)).rejects.toThrow('`resolution` is -1; allowed: metres per pixel in 0.0001…1');
    await expect(floorPlanFromFiles(wasm, YAML.replace('free_thresh: 0.196', 'free_thresh: 0.9'), f)).rejects.toThrow('`occupied_thresh` is 0.65; allowed: a number above free_thresh (0.9)');
    await expect(floorPlanFromFiles(wasm, YAML, [{ name: 'l.pgm', bytes: lPgm().subarray(0, 20) }])).rejects.toThrow('the PGM is truncated: its header promises 24 samples, the file holds 9');
    await expect(floorPlanFromFiles(wasm, YAML, [{ name: 'l.pgm', bytes: enc.encode('P5 40000 40000 255 ') }])).rejects.toThrow(/too large; allowed up to 16384 px a side/);
    await expect(floorPlanFromFiles(wasm, '{{{', f)).rejects.toThrow(/the map YAML cannot be read/);
    await expect(robotMapPng(wasm, new Uint8Array([1, 2, 3]))).rejects.toThrow(/blob/i);
  });

  it('exports the robot map of a real Core driven against the real Emulator, walls where the room has them', async () => {
    // A 1.6 m × 1.2 m room at 20 mm/px with 100 mm walls; the robot turns on the spot in the middle.
    const W = 80, H = 60, S = 20;
    const rgba = new Uint8Array(W * H * 4);
    for (let r = 0; r < H; r++) for (let c = 0; c < W; c++) if (r < 5 || c < 5 || r >= H - 5 || c >= W - 5) rgba[(r * W + c) * 4 + 3] = 255;
    const start = { x_mm: 800, y_mm: 600, heading_deg: 0 };
    const emu = emulatorFrom(wasm, { rgba, width_px: W, height_px: H, mm_per_px: S, start, seed: 1, noise: false });
    const core = coreFrom(wasm, { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: true }, start);
    emu.write(core.startupBytes());
    let t = 0;
    for (let i = 0; i < 40 * 66; i++) {
      t += 15;
      core.onSerialBytes(emu.advance(15));
      if (i % 10 === 0) core.setJoystick(-0.6, 0); // spin in place: the IR ray sweeps every wall
      emu.write(core.tick(t));
    }
    const blob = core.exportMaps();
    const files = robotMapFiles(wasm, blob, 'robot');
    expect(files.yaml).toContain('image: robot.pgm\n');
    const meta = Object.fromEntries(files.yaml.trim().split('\n').map((l) => [l.slice(0, l.indexOf(':')), l.slice(l.indexOf(':') + 1).trim()]));
    const res = Number(meta.resolution);
    const [ox, oy] = (JSON.parse(meta.origin) as number[]);
    const { w, h, px } = pgmPixels(files.pgm);
    let occupied = 0, near = 0;
    for (let r = 0; r < h; r++) {
      for (let c = 0; c < w; c++) {
        if (px[r * w + c] !== 0) continue;
        occupied++;
        // map_server's placement (y up), then our floor frame (y down): x = 1000 X, y = −1000 Y.
        const X = ox + (c + 0.5) * res, Y = oy + (h - r - 0.5) * res;
        const x = X * 1000, y = -Y * 1000;
        const toWall = Math.min(Math.abs(x - 100), Math.abs(x - 1500), Math.abs(y - 100), Math.abs(y - 1100));
        if (toWall <= res * 1000 * 1.5) near++;
      }
    }
    expect(Math.abs(core.snapshot().pose.heading_deg - start.heading_deg)).toBeGreaterThan(1); // it turned
    expect(occupied).toBeGreaterThan(20);
    expect(near / occupied).toBeGreaterThanOrEqual(0.95);
    // The PNG carries the same shades; the heat map PNG is a PNG.
    // The greyscale PNG holds the PGM's shades pixel for pixel, and reads back through a YAML naming it.
    const png = await robotMapPng(wasm, blob);
    const dec = decodePng(png);
    expect([dec.width, dec.height, dec.channels, dec.depth]).toEqual([w, h, 1, 8]);
    expect(Array.from(dec.data as Uint8Array)).toEqual(Array.from(px));
    const viaPng = await floorPlanFromFiles(wasm, files.yaml.replace('robot.pgm', 'robot.png'), [{ name: 'robot.png', bytes: png }]);
    const viaPgm = await floorPlanFromFiles(wasm, files.yaml, [{ name: 'robot.pgm', bytes: files.pgm }]);
    expect(Array.from(viaPng.rgba)).toEqual(Array.from(viaPgm.rgba));
    const heat = decodePng(await heatMapPng(wasm, blob, '#00c000', '#e00000'));
    expect(heat.channels).toBe(4);
    expect((heat.data as Uint8Array).some((v, i) => i % 4 === 3 && v > 0)).toBe(true); // heat painted where it drove
    await expect(heatMapPng(wasm, blob, 'green', '#e00000')).rejects.toThrow('colour "green" is not #rrggbb');
    core.free();
    emu.free();
  });
});

describe('task files through the registry', () => {
  it('accepts what the Task Manager would queue and names what it would refuse', () => {
    const check = (n: string, p: Record<string, unknown>) => taskCheck(wasm, n, p);
    expect(check('test-move', { pattern: 'square', size_mm: '600', speed_mm_s: 250 })).toBeNull();
    expect(check('spline-navigation', { nav: [[1500, 1900], [2200, 2300]] })).toBeNull();
    expect(check('test-move', { size_mm: 1e9 })).toMatch(/size_mm/);
    expect(check('test-move', { size_mm: 1e9 })).toMatch(/allowed|outside/);
    expect(check('fly', {})).toMatch(/fly/);
    expect(check('discovery', { speed: 1 })).toMatch(/speed/);
    const text = taskFileText([{ name: 'test-move', params: { pattern: 'circle', size_mm: '800' } }, { name: 'discovery', params: { max_s: 30 } }], [[10, 20]]);
    expect(parseTaskFile(text, check).tasks).toHaveLength(2);
    const bad = text.replace('"800"', '"80000"');
    expect(() => parseTaskFile(bad, check)).toThrow(TaskFileError);
    expect(() => parseTaskFile(bad, check)).toThrow(/tasks\[0\] \(test-move\): .*size_mm/);
  });
});
