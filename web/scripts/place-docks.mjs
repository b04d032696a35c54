// Places a Home Base on every bundled floor plan and writes it into public/maps/index.json
// (`dock_x_mm`, `dock_y_mm`, `dock_heading_deg`: the emitter, beams along the heading).
//
//   node web/scripts/place-docks.mjs          # rewrites index.json, prints each choice
//   node web/scripts/place-docks.mjs --dry    # prints only
//
// The rules (checked again, independently, by tests/unit/maps-home-base.test.ts): the emitter stands on
// open floor against a wall (wall within 100 mm behind it across the base's width), its beams face
// into the room, the robot on the contacts (200 mm in front, 165 mm radius) fits, and 1.5 m in front
// of it is free for the robot's width so the docking approach is straight. Among the spots that pass,
// the one nearest the start pose by driving distance wins: the base lands in the start's room.
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { decodePngRgba } from './png-rgba.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '../..');
const INDEX = join(ROOT, 'public/maps/index.json');

export const ROBOT_RADIUS_MM = 165;
/** The robot's centre on the contacts, in front of the emitter (the emulator's home_base.rs). */
export const CONTACT_OFFSET_MM = 200;
export const APPROACH_MM = 1500;
export const BEHIND_MM = 100;
/** Half the base's width: the wall must be behind it over this much to either side. */
const BASE_HALF_WIDTH_MM = 150;
/** Extra room beside the robot on the approach, so the placement passes checks that round differently. */
const MARGIN_MM = 50;
/** The robot's start and the base must not overlap. */
const MIN_START_DISTANCE_MM = 600;

/** Heading θ faces (cos θ, −sin θ): y points down on the map (docs/ARCHITECTURE.md, Frame and units). */
function dir(headingDeg) {
  const t = (headingDeg * Math.PI) / 180;
  return [Math.cos(t), -Math.sin(t)];
}

/** Squared distance (px²) from each pixel centre to the nearest wall pixel centre (Felzenszwalb's 1-D passes). */
export function distanceField(wall, w, h) {
  const INF = 1e12;
  const f = new Float64Array(w * h);
  const line = (get, set, n) => {
    const v = new Int32Array(n);
    const z = new Float64Array(n + 1);
    const vals = new Float64Array(n);
    for (let q = 0; q < n; q++) vals[q] = get(q);
    let k = 0;
    v[0] = 0;
    z[0] = -INF;
    z[1] = INF;
    for (let q = 1; q < n; q++) {
      let s;
      for (;;) {
        const p = v[k];
        s = (vals[q] + q * q - (vals[p] + p * p)) / (2 * q - 2 * p);
        if (s > z[k] || k === 0) break;
        k--;
      }
      if (s <= z[k]) s = z[k];
      k++;
      v[k] = q;
      z[k] = s;
      z[k + 1] = INF;
    }
    k = 0;
    for (let q = 0; q < n; q++) {
      while (z[k + 1] < q) k++;
      const p = v[k];
      set(q, (q - p) * (q - p) + vals[p]);
    }
  };
  for (let i = 0; i < w * h; i++) f[i] = wall[i] ? 0 : INF;
  for (let x = 0; x < w; x++) line((y) => f[y * w + x], (y, d) => (f[y * w + x] = d), h);
  for (let y = 0; y < h; y++) line((x) => f[y * w + x], (x, d) => (f[y * w + x] = d), w);
  return f;
}

export function placeDock(map, png) {
  const { width: w, height: hgt, rgba } = png;
  const mpp = map.mm_per_px;
  const wall = new Uint8Array(w * hgt);
  for (let i = 0; i < w * hgt; i++) wall[i] = rgba[i * 4 + 3] === 255 ? 1 : 0;
  const field = distanceField(wall, w, hgt);
  const pix = (x, y) => [Math.floor(x / mpp), Math.floor(y / mpp)];
  const inside = (c, r) => c >= 0 && r >= 0 && c < w && r < hgt;
  const isWall = (x, y) => {
    const [c, r] = pix(x, y);
    return !inside(c, r) || wall[r * w + c] === 1;
  };
  // Driving distance (in pixel steps) from the start through the robot's free space.
  // A pixel the robot's centre can be on (its disc, measured between pixel centres, clear of walls).
  const free = (i) => Math.sqrt(field[i]) * mpp >= ROBOT_RADIUS_MM;
  const steps = new Int32Array(w * hgt).fill(-1);
  const [sc, sr] = pix(map.start_x_mm, map.start_y_mm);
  const queue = [sr * w + sc];
  steps[queue[0]] = 0;
  for (let qi = 0; qi < queue.length; qi++) {
    const i = queue[qi];
    const c = i % w;
    const r = (i - c) / w;
    for (const [dc, dr] of [[1, 0], [-1, 0], [0, 1], [0, -1]]) {
      const nc = c + dc;
      const nr = r + dr;
      const j = nr * w + nc;
      if (inside(nc, nr) && steps[j] < 0 && free(j)) {
        steps[j] = steps[i] + 1;
        queue.push(j);
      }
    }
  }

  let best = null;
  for (let r = 0; r < hgt; r++) {
    for (let c = 0; c < w; c++) {
      if (wall[r * w + c]) continue;
      const touches = [[1, 0], [-1, 0], [0, 1], [0, -1]].some(([dc, dr]) => !inside(c + dc, r + dr) || wall[(r + dr) * w + c + dc]);
      if (!touches) continue;
      // The wall's normal from the walls around: the beams point away from them.
      let nx = 0;
      let ny = 0;
      for (let dr = -3; dr <= 3; dr++) {
        for (let dc = -3; dc <= 3; dc++) {
          if (!inside(c + dc, r + dr) || wall[(r + dr) * w + c + dc]) {
            nx -= dc;
            ny -= dr;
          }
        }
      }
      if (Math.hypot(nx, ny) < 1e-9) continue;
      // In 5° steps; a wall within 10° of the map's axes is taken as square to them (the window's
      // normal leans near a corner).
      const raw = (Math.atan2(-ny, nx) * 180) / Math.PI;
      const square = Math.round(raw / 90) * 90;
      const heading = Math.abs(raw - square) <= 10 ? square : Math.round(raw / 5) * 5;
      const x = (c + 0.5) * mpp;
      const y = (r + 0.5) * mpp;
      const candidate = { x, y, heading };
      if (!passes(candidate)) continue;
      const [d0, d1] = dir(heading);
      const [cc, cr] = pix(x + d0 * CONTACT_OFFSET_MM, y + d1 * CONTACT_OFFSET_MM);
      const s = steps[cr * w + cc];
      if (s < 0) continue; // not reachable from the start
      if (Math.hypot(x - map.start_x_mm, y - map.start_y_mm) < MIN_START_DISTANCE_MM) continue;
      // A room's own wall (solid for 600 mm behind the base, or the map's edge) rather than a pillar
      // or a table leg: such a spot costs as much as a 25 m longer drive.
      // And a straight stretch of wall, not a corner the base would stand on at a slant.
      const score = s + (deep(candidate) ? 0 : 25_000 / mpp) + (flat(candidate) ? 0 : 25_000 / mpp);
      if (!best || score < best.score) best = { ...candidate, score };
    }
  }
  if (!best) throw new Error(`${map.name}: no spot against a wall has ${APPROACH_MM} mm of free approach for the robot reachable from the start`);
  return { dock_x_mm: best.x, dock_y_mm: best.y, dock_heading_deg: normalizeDeg(best.heading) };

  function deep({ x, y, heading }) {
    const [dx, dy] = dir(heading);
    let d = 0;
    while (d <= BEHIND_MM && !isWall(x - dx * d, y - dy * d)) d += 5;
    for (let e = d; e <= d + 600; e += 10) if (!isWall(x - dx * e, y - dy * e)) return false;
    return true;
  }

  function flat({ x, y, heading }) {
    const [dx, dy] = dir(heading);
    for (const l of [-300, 300]) {
      let backed = false;
      for (let d = 0; d <= 1.5 * BEHIND_MM && !backed; d += 5) backed = isWall(x - dy * l - dx * d, y + dx * l - dy * d);
      if (!backed) return false;
    }
    return true;
  }

  function passes({ x, y, heading }) {
    const [dx, dy] = dir(heading);
    const [lx, ly] = [-dy, dx]; // a perpendicular (which side does not matter: both are checked)
    for (const l of [-BASE_HALF_WIDTH_MM, -BASE_HALF_WIDTH_MM / 2, 0, BASE_HALF_WIDTH_MM / 2, BASE_HALF_WIDTH_MM]) {
      let backed = false;
      for (let d = 0; d <= BEHIND_MM && !backed; d += 5) backed = isWall(x + lx * l - dx * d, y + ly * l - dy * d);
      if (!backed) return false;
    }
    // The approach: every point of the strip in front, as wide as the robot plus the margin, is floor.
    const half = ROBOT_RADIUS_MM + MARGIN_MM;
    for (let d = CONTACT_OFFSET_MM; d <= APPROACH_MM; d += 10) {
      for (let l = -half; l <= half; l += 10) if (isWall(x + dx * d + lx * l, y + dy * d + ly * l)) return false;
    }
    // The robot on the contacts (its disc reaches back towards the base), with a little room.
    const [cx, cy] = [x + dx * CONTACT_OFFSET_MM, y + dy * CONTACT_OFFSET_MM];
    for (let a = -half; a <= half; a += 10) {
      for (let b = -half; b <= half; b += 10) {
        if (Math.hypot(a, b) <= ROBOT_RADIUS_MM + 15 && isWall(cx + a, cy + b)) return false;
      }
    }
    return true;
  }
}

function normalizeDeg(d) {
  const n = ((((d + 180) % 360) + 360) % 360) - 180;
  return n === -180 ? 180 : n;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const dry = process.argv.includes('--dry');
  const index = JSON.parse(readFileSync(INDEX, 'utf8'));
  for (const m of index.maps) {
    const png = decodePngRgba(readFileSync(join(ROOT, 'public/maps', m.file)), m.file);
    const dock = placeDock(m, png);
    Object.assign(m, dock);
    console.log(`${m.name}: Home Base at (${dock.dock_x_mm}, ${dock.dock_y_mm}) mm, beams at ${dock.dock_heading_deg}°`);
  }
  if (!dry) {
    writeFileSync(INDEX, JSON.stringify(index, null, 1));
    console.log(`wrote ${INDEX}`);
  }
}
