// The generated floor plans (web/scripts/dev/synth-floorplans.mjs) that benchmarks use as rooms no
// strategy was tuned on: checked from their pixels, not with the generator's own code — the same seed
// gives the same bytes, every room can be reached by the robot through its doors, the start has the
// index.json convention's clearance, and the Home Base stands on floor against a wall.
import { describe, expect, it } from 'vitest';
import { decodePngRgba } from '../../web/scripts/png-rgba.mjs';
import { synthPlan } from '../../web/scripts/dev/synth-floorplans.mjs';

const ROBOT_RADIUS_MM = 165;
const SEEDS = [1, 2, 3];
// Drawing a plan and placing its base takes about a second.
const SLOW_MS = 30_000;

function wallsOf(png: Uint8Array) {
  const p = decodePngRgba(png, 'plan');
  const wall = (c: number, r: number) => c < 0 || r < 0 || c >= p.width || r >= p.height || p.rgba[(r * p.width + c) * 4 + 3] === 255;
  return { ...p, wall };
}

/** Pixels the robot's centre can stand on: no wall pixel centre within its radius (brute force). */
function standable(w: ReturnType<typeof wallsOf>, mmPerPx: number): Uint8Array {
  const out = new Uint8Array(w.width * w.height);
  const k = Math.ceil(ROBOT_RADIUS_MM / mmPerPx);
  for (let r = 0; r < w.height; r++) {
    for (let c = 0; c < w.width; c++) {
      let ok = !w.wall(c, r);
      for (let dr = -k; dr <= k && ok; dr++) for (let dc = -k; dc <= k && ok; dc++) if (Math.hypot(dc, dr) * mmPerPx < ROBOT_RADIUS_MM && w.wall(c + dc, r + dr)) ok = false;
      out[r * w.width + c] = ok ? 1 : 0;
    }
  }
  return out;
}

describe('synthetic floor plans', () => {
  it('the same seed draws the same plan, and another seed another', () => {
    const a = synthPlan(3);
    const b = synthPlan(3);
    expect(Buffer.from(a.png).equals(Buffer.from(b.png))).toBe(true);
    expect(a.entry).toEqual(b.entry);
    expect(Buffer.from(synthPlan(4).png).equals(Buffer.from(a.png))).toBe(false);
  }, SLOW_MS);

  it.each(SEEDS)('seed %i: every room is reachable from the start, which has 400 mm of clearance, and the base is against a wall', (seed) => {
    const { entry, png } = synthPlan(seed);
    const mpp = entry.mm_per_px;
    const w = wallsOf(png);
    expect([w.width, w.height]).toEqual([entry.width_px, entry.height_px]);
    expect(entry.rooms).toBeGreaterThanOrEqual(2);
    const stand = standable(w, mpp);
    const sc = Math.floor(entry.start_x_mm / mpp);
    const sr = Math.floor(entry.start_y_mm / mpp);
    // Clearance: no wall pixel centre within 400 mm of the start.
    const k = Math.ceil(400 / mpp);
    for (let dr = -k; dr <= k; dr++) for (let dc = -k; dc <= k; dc++) if (Math.hypot(dc, dr) * mpp < 400) expect(w.wall(sc + dc, sr + dr)).toBe(false);
    // Reachability: flood the standable pixels from the start; every standable pixel is reached.
    const seen = new Uint8Array(stand.length);
    const queue = [sr * w.width + sc];
    seen[queue[0]] = 1;
    for (let q = 0; q < queue.length; q++) {
      const i = queue[q];
      const c = i % w.width;
      for (const [j, ok] of [[i - 1, c > 0], [i + 1, c < w.width - 1], [i - w.width, true], [i + w.width, true]] as const) {
        if (ok && j >= 0 && j < stand.length && stand[j] && !seen[j]) {
          seen[j] = 1;
          queue.push(j);
        }
      }
    }
    const standCount = stand.reduce((a, v) => a + v, 0);
    expect(queue.length).toBe(standCount);
    expect(entry.reachable_share).toBe(1);
    // The base: its emitter on floor, a wall within 100 mm behind it.
    const t = (entry.dock_heading_deg * Math.PI) / 180;
    const [dx, dy] = [Math.cos(t), -Math.sin(t)];
    const px = (x: number, y: number) => w.wall(Math.floor(x / mpp), Math.floor(y / mpp));
    expect(px(entry.dock_x_mm, entry.dock_y_mm)).toBe(false);
    let behind = false;
    for (let d = 0; d <= 100 && !behind; d += 5) behind = px(entry.dock_x_mm - dx * d, entry.dock_y_mm - dy * d);
    expect(behind).toBe(true);
    // The robot on the contacts (200 mm in front) stands on floor it can reach.
    const cc = Math.floor((entry.dock_x_mm + dx * 200) / mpp);
    const cr = Math.floor((entry.dock_y_mm + dy * 200) / mpp);
    expect(seen[cr * w.width + cc]).toBe(1);
  }, SLOW_MS);
});
