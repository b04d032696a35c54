// Floor plans that are in no repository, for checking that exploration and the mission work in rooms
// in general and not only on the bundled maps. Each plan is a flat or a small lab drawn from a seed:
// an outer wall, rooms cut by binary space partitioning with one door in every cut (so every room is
// reachable), and furniture of the kinds that trouble a robot with one IR range finder — tables on four
// 50 mm legs, cabinets and sofas against the walls, a free-standing pillar. The start and the Home Base
// follow the bundled maps' rules (public/maps/index.json's convention; web/scripts/place-docks.mjs).
//
//   node web/scripts/dev/synth-floorplans.mjs --out /tmp/plans [--count 4] [--seed 1]
//   node web/scripts/bench-sustain.mjs --maps-dir /tmp/plans      # or bench-explore.mjs
//
// The output folder gets one RGBA PNG per plan (alpha 255 = wall, 50 mm/px) and an index.json.
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { encode } from 'fast-png';
import { distanceField, placeDock, ROBOT_RADIUS_MM } from '../place-docks.mjs';

const MM_PER_PX = 50;
const WALL_MM = 100;
const MIN_ROOM_MM = 2400;
const DOOR_MM = [800, 1000];
/** index.json's rule for the start: this much clearance to the nearest wall. */
const START_CLEARANCE_MM = 400;

/** A small, seedable PRNG (mulberry32): the same seed draws the same plan on every machine. */
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

class Plan {
  constructor(wMm, hMm) {
    this.w = Math.round(wMm / MM_PER_PX);
    this.h = Math.round(hMm / MM_PER_PX);
    this.wall = new Uint8Array(this.w * this.h);
    /** Floor kept clear (doorways and their approach), in pixels. */
    this.keep = new Uint8Array(this.w * this.h);
  }
  /** Sets the pixels whose centres fall in [x0,x1)×[y0,y1) mm to `v` in `layer`. */
  fill(layer, x0, y0, x1, y1, v = 1) {
    const c0 = Math.max(0, Math.round(x0 / MM_PER_PX));
    const c1 = Math.min(this.w, Math.round(x1 / MM_PER_PX));
    const r0 = Math.max(0, Math.round(y0 / MM_PER_PX));
    const r1 = Math.min(this.h, Math.round(y1 / MM_PER_PX));
    for (let r = r0; r < r1; r++) for (let c = c0; c < c1; c++) layer[r * this.w + c] = v;
  }
  /** True when any pixel of the box is kept clear. */
  keptIn(x0, y0, x1, y1) {
    return this.any(this.keep, x0, y0, x1, y1);
  }
  any(layer, x0, y0, x1, y1) {
    const c0 = Math.max(0, Math.floor(x0 / MM_PER_PX));
    const c1 = Math.min(this.w, Math.ceil(x1 / MM_PER_PX));
    const r0 = Math.max(0, Math.floor(y0 / MM_PER_PX));
    const r1 = Math.min(this.h, Math.ceil(y1 / MM_PER_PX));
    for (let r = r0; r < r1; r++) for (let c = c0; c < c1; c++) if (layer[r * this.w + c]) return true;
    return false;
  }
}

/** Splits `room` (mm, inside the walls) until every part is small; each cut is a wall with a door. */
function partition(plan, room, rand, rooms) {
  const { x0, y0, x1, y1 } = room;
  const wide = x1 - x0;
  const tall = y1 - y0;
  const splitX = wide >= tall;
  const span = splitX ? wide : tall;
  if (span < 2 * MIN_ROOM_MM + WALL_MM || (span < 5000 && rand() < 0.35)) {
    rooms.push(room);
    return;
  }
  // A cut must not run into a doorway of the walls around it.
  let at = null;
  for (let tries = 0; tries < 10 && at === null; tries++) {
    const a = Math.round((splitX ? x0 : y0) + MIN_ROOM_MM + rand() * (span - 2 * MIN_ROOM_MM - WALL_MM));
    if (!(splitX ? plan.keptIn(a, y0, a + WALL_MM, y1) : plan.keptIn(x0, a, x1, a + WALL_MM))) at = a;
  }
  if (at === null) {
    rooms.push(room);
    return;
  }
  const door = DOOR_MM[0] + rand() * (DOOR_MM[1] - DOOR_MM[0]);
  const along0 = splitX ? y0 : x0;
  const along1 = splitX ? y1 : x1;
  const d0 = along0 + 300 + rand() * Math.max(0, along1 - along0 - 600 - door);
  if (splitX) {
    plan.fill(plan.wall, at, y0, at + WALL_MM, y1);
    plan.fill(plan.wall, at, d0, at + WALL_MM, d0 + door, 0);
    plan.fill(plan.keep, at - 700, d0, at + WALL_MM + 700, d0 + door);
    partition(plan, { x0, y0, x1: at, y1 }, rand, rooms);
    partition(plan, { x0: at + WALL_MM, y0, x1, y1 }, rand, rooms);
  } else {
    plan.fill(plan.wall, x0, at, x1, at + WALL_MM);
    plan.fill(plan.wall, d0, at, d0 + door, at + WALL_MM, 0);
    plan.fill(plan.keep, d0, at - 700, d0 + door, at + WALL_MM + 700);
    partition(plan, { x0, y0, x1, y1: at }, rand, rooms);
    partition(plan, { x0, y0: at + WALL_MM, x1, y1 }, rand, rooms);
  }
}

/** Tries to put a box somewhere in the room (against a wall when `againstWall`), clear of doorways. */
function placeBox(plan, room, rand, wMm, dMm, againstWall) {
  for (let tries = 0; tries < 20; tries++) {
    const turned = rand() < 0.5;
    const bw = turned ? dMm : wMm;
    const bh = turned ? wMm : dMm;
    if (bw > room.x1 - room.x0 - 600 || bh > room.y1 - room.y0 - 600) continue;
    let x = room.x0 + rand() * (room.x1 - room.x0 - bw);
    let y = room.y0 + rand() * (room.y1 - room.y0 - bh);
    if (againstWall) {
      const side = Math.floor(rand() * 4);
      if (side === 0) x = room.x0;
      else if (side === 1) x = room.x1 - bw;
      else if (side === 2) y = room.y0;
      else y = room.y1 - bh;
    } else {
      x = Math.min(Math.max(x, room.x0 + 500), room.x1 - bw - 500);
      y = Math.min(Math.max(y, room.y0 + 500), room.y1 - bh - 500);
    }
    // Against a wall the box touches it; anywhere it keeps clear of doorways and of other furniture.
    if (plan.keptIn(x - 50, y - 50, x + bw + 50, y + bh + 50) || plan.any(plan.wall, x + 1, y + 1, x + bw - 1, y + bh - 1)) continue;
    if (!againstWall && plan.any(plan.wall, x - 400, y - 400, x + bw + 400, y + bh + 400)) continue;
    return { x, y, bw, bh };
  }
  return null;
}

function furnish(plan, room, rand) {
  // A cabinet or sofa against a wall.
  if (rand() < 0.8) {
    const b = placeBox(plan, room, rand, 1000 + rand() * 1000, 450 + rand() * 450, true);
    if (b) plan.fill(plan.wall, b.x, b.y, b.x + b.bw, b.y + b.bh);
  }
  // A table on four legs: the robot passes under it only where it is tall enough; here it is not (a
  // 50 mm leg at each corner is what the IR sees, the top is above it), so the legs are the obstacle.
  if (rand() < 0.6) {
    const b = placeBox(plan, room, rand, 1000 + rand() * 600, 700 + rand() * 300, false);
    if (b) {
      for (const [lx, ly] of [[b.x, b.y], [b.x + b.bw - 50, b.y], [b.x, b.y + b.bh - 50], [b.x + b.bw - 50, b.y + b.bh - 50]]) plan.fill(plan.wall, lx, ly, lx + 50, ly + 50);
    }
  }
  // A free-standing pillar.
  if (rand() < 0.25) {
    const b = placeBox(plan, room, rand, 250, 250, false);
    if (b) plan.fill(plan.wall, b.x, b.y, b.x + 250, b.y + 250);
  }
}

/** The start: a free pixel with the clearance, in the largest region the robot's centre can reach, nearest its centroid. */
function startOf(plan, field) {
  const { w, h } = plan;
  const clear = (i) => Math.sqrt(field[i]) * MM_PER_PX >= ROBOT_RADIUS_MM;
  const label = new Int32Array(w * h).fill(-1);
  let best = null;
  for (let s = 0; s < w * h; s++) {
    if (label[s] >= 0 || !clear(s)) continue;
    const members = [s];
    label[s] = s;
    for (let k = 0; k < members.length; k++) {
      const i = members[k];
      const c = i % w;
      for (const j of [i - 1, i + 1, i - w, i + w]) {
        if (j < 0 || j >= w * h || Math.abs((j % w) - c) > 1 || label[j] >= 0 || !clear(j)) continue;
        label[j] = s;
        members.push(j);
      }
    }
    if (!best || members.length > best.length) best = members;
  }
  if (!best) throw new Error('no free floor for the robot');
  const mx = best.reduce((a, i) => a + (i % w), 0) / best.length;
  const my = best.reduce((a, i) => a + Math.floor(i / w), 0) / best.length;
  let start = null;
  for (const i of best) {
    if (Math.sqrt(field[i]) * MM_PER_PX < START_CLEARANCE_MM) continue;
    const d = Math.hypot((i % w) - mx, Math.floor(i / w) - my);
    if (!start || d < start.d) start = { i, d };
  }
  if (!start) throw new Error(`no floor with ${START_CLEARANCE_MM} mm of clearance`);
  // The floor the robot's disc can sweep: within its radius of a centre it can reach.
  const centres = new Uint8Array(w * h);
  for (const i of best) centres[i] = 1;
  const near = distanceField(centres, w, h);
  let swept = 0;
  for (let i = 0; i < w * h; i++) if (!plan.wall[i] && Math.sqrt(near[i]) * MM_PER_PX <= ROBOT_RADIUS_MM) swept++;
  return {
    x_mm: ((start.i % w) + 0.5) * MM_PER_PX,
    y_mm: (Math.floor(start.i / w) + 0.5) * MM_PER_PX,
    sweepable_m2: (swept * MM_PER_PX * MM_PER_PX) / 1e6,
    /** Free pixels the robot's centre can be on, and of those how many it can reach from the start. */
    centre_px: w * h - label.reduce((a, v) => a + (v < 0 ? 1 : 0), 0),
    reachable_centre_px: best.length,
  };
}

export function synthPlan(seed) {
  const rand = rng(seed * 7919 + 17);
  const wMm = Math.round((8000 + rand() * 8000) / MM_PER_PX) * MM_PER_PX;
  const hMm = Math.round((6000 + rand() * 6000) / MM_PER_PX) * MM_PER_PX;
  const plan = new Plan(wMm + 2 * WALL_MM, hMm + 2 * WALL_MM);
  plan.fill(plan.wall, 0, 0, plan.w * MM_PER_PX, plan.h * MM_PER_PX);
  plan.fill(plan.wall, WALL_MM, WALL_MM, WALL_MM + wMm, WALL_MM + hMm, 0);
  const rooms = [];
  partition(plan, { x0: WALL_MM, y0: WALL_MM, x1: WALL_MM + wMm, y1: WALL_MM + hMm }, rand, rooms);
  for (const room of rooms) furnish(plan, room, rand);
  const field = distanceField(plan.wall, plan.w, plan.h);
  const start = startOf(plan, field);
  const rgba = new Uint8Array(plan.w * plan.h * 4);
  for (let i = 0; i < plan.w * plan.h; i++) rgba[i * 4 + 3] = plan.wall[i] ? 255 : 0;
  const name = `synth_${seed}`;
  const entry = {
    name,
    file: `${name}.png`,
    width_px: plan.w,
    height_px: plan.h,
    mm_per_px: MM_PER_PX,
    free_area_m2: +((plan.wall.reduce((a, v) => a + (v ? 0 : 1), 0) * MM_PER_PX * MM_PER_PX) / 1e6).toFixed(2),
    robot_sweepable_area_m2: +start.sweepable_m2.toFixed(2),
    rooms: rooms.length,
    reachable_share: +(start.reachable_centre_px / start.centre_px).toFixed(4),
    start_x_mm: start.x_mm,
    start_y_mm: start.y_mm,
    license: 'generated (web/scripts/dev/synth-floorplans.mjs)',
  };
  const dock = placeDock(entry, { width: plan.w, height: plan.h, rgba });
  return { entry: { ...entry, ...dock }, png: encode({ width: plan.w, height: plan.h, channels: 4, depth: 8, data: rgba }) };
}

function parseArgs(argv) {
  const o = { out: null, count: 4, seed: 1 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => {
      const x = argv[++i];
      if (x === undefined) throw new Error(`${a} needs a value`);
      return x;
    };
    if (a === '--out') o.out = v();
    else if (a === '--count') o.count = Number(v());
    else if (a === '--seed') o.seed = Number(v());
    else throw new Error(`unknown option ${a} (allowed: --out DIR, --count N, --seed N)`);
  }
  if (!o.out) throw new Error('--out DIR is required');
  if (!Number.isInteger(o.count) || o.count < 1 || o.count > 100) throw new Error(`--count ${o.count}: an integer 1…100`);
  if (!Number.isInteger(o.seed) || o.seed < 0) throw new Error(`--seed ${o.seed}: a non-negative integer`);
  return o;
}

if (process.argv[1] && path.resolve(process.argv[1]) === path.resolve(new URL(import.meta.url).pathname)) {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`synth-floorplans: ${e.message}`);
    process.exit(2);
  }
  mkdirSync(opts.out, { recursive: true });
  const maps = [];
  for (let k = 0; k < opts.count; k++) {
    const { entry, png } = synthPlan(opts.seed + k);
    writeFileSync(path.join(opts.out, entry.file), png);
    maps.push(entry);
    console.log(`${entry.name}: ${entry.width_px}×${entry.height_px} px, ${entry.free_area_m2} m² free, ${entry.rooms} rooms, start (${entry.start_x_mm}, ${entry.start_y_mm}), base (${entry.dock_x_mm}, ${entry.dock_y_mm}, ${entry.dock_heading_deg}°)`);
  }
  writeFileSync(path.join(opts.out, 'index.json'), JSON.stringify({ convention: 'as public/maps/index.json', robot_radius_mm: ROBOT_RADIUS_MM, maps }, null, 1));
}
