// Every bundled floor plan has a Home Base (public/maps/index.json, placed by web/scripts/place-docks.mjs)
// that a robot can dock on: checked here from the map's pixels with the rules themselves, not with the
// placing script's code — the emitter on floor with a wall close behind it across the base's width,
// the robot's charging spot (200 mm in front, 165 mm radius) clear, and a straight 1.5 m approach as
// wide as the robot clear of walls.
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { decodePngRgba } from '../../web/scripts/png-rgba.mjs';
import { CONTACT_OFFSET_MM } from '../../web/src/ui/interface/viewport/home-base';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '../..');
const ROBOT_RADIUS_MM = 165;

interface MapEntry {
  name: string;
  file: string;
  mm_per_px: number;
  start_x_mm: number;
  start_y_mm: number;
  dock_x_mm?: number;
  dock_y_mm?: number;
  dock_heading_deg?: number;
}

const index = JSON.parse(readFileSync(join(ROOT, 'public/maps/index.json'), 'utf8')) as { maps: MapEntry[] };

function wallTest(m: MapEntry): (x: number, y: number) => boolean {
  const png = decodePngRgba(readFileSync(join(ROOT, 'public/maps', m.file)), m.file);
  return (x, y) => {
    const c = Math.floor(x / m.mm_per_px);
    const r = Math.floor(y / m.mm_per_px);
    if (c < 0 || r < 0 || c >= png.width || r >= png.height) return true;
    return png.rgba[(r * png.width + c) * 4 + 3] === 255;
  };
}

/** Wall pixels whose square overlaps the disc (centre x, y), found on a 10 mm raster of the disc. */
function discHitsWall(wall: (x: number, y: number) => boolean, x: number, y: number, r: number): boolean {
  for (let a = -r; a <= r; a += 10) for (let b = -r; b <= r; b += 10) if (a * a + b * b <= r * r && wall(x + a, y + b)) return true;
  return false;
}

describe('the Home Base of each bundled map', () => {
  it('the rule check itself fails for a base facing a wall and for one in the open', () => {
    const m = index.maps.find((x) => x.name === 'turtlebot3_world')!;
    const wall = wallTest(m);
    const [x, y, th] = [m.dock_x_mm!, m.dock_y_mm!, m.dock_heading_deg!];
    expect(problems(wall, x, y, th + 180)).not.toEqual([]);
    expect(problems(wall, m.start_x_mm, m.start_y_mm, th)).not.toEqual([]);
  });

  for (const m of index.maps) {
    it(`${m.name}: emitter against a wall, charging spot free, 1.5 m approach free`, () => {
      expect(typeof m.dock_x_mm, 'dock_x_mm').toBe('number');
      expect(typeof m.dock_y_mm, 'dock_y_mm').toBe('number');
      expect(typeof m.dock_heading_deg, 'dock_heading_deg').toBe('number');
      const wall = wallTest(m);
      expect(problems(wall, m.dock_x_mm!, m.dock_y_mm!, m.dock_heading_deg!)).toEqual([]);
      // Not where the robot starts: the base and the robot would overlap.
      expect(Math.hypot(m.dock_x_mm! - m.start_x_mm, m.dock_y_mm! - m.start_y_mm)).toBeGreaterThan(ROBOT_RADIUS_MM + 200);
    });
  }
});

function problems(wall: (x: number, y: number) => boolean, x: number, y: number, headingDeg: number): string[] {
  const t = (headingDeg * Math.PI) / 180;
  const [dx, dy] = [Math.cos(t), -Math.sin(t)]; // y down: heading θ faces (cos θ, −sin θ)
  const [lx, ly] = [-dy, dx];
  const out: string[] = [];
  if (wall(x, y)) out.push('the emitter is inside a wall');
  for (const l of [-100, 0, 100]) {
    let backed = false;
    for (let d = 0; d <= 100 && !backed; d += 5) backed = wall(x + lx * l - dx * d, y + ly * l - dy * d);
    if (!backed) out.push(`no wall within 100 mm behind the emitter at ${l} mm to its side`);
  }
  const cx = x + dx * CONTACT_OFFSET_MM;
  const cy = y + dy * CONTACT_OFFSET_MM;
  if (discHitsWall(wall, cx, cy, ROBOT_RADIUS_MM)) out.push('the robot on the contacts overlaps a wall');
  for (let d = CONTACT_OFFSET_MM; d <= 1500; d += 10) {
    for (let l = -ROBOT_RADIUS_MM; l <= ROBOT_RADIUS_MM; l += 10) {
      if (wall(x + dx * d + lx * l, y + dy * d + ly * l)) {
        out.push(`the approach is blocked ${d} mm in front, ${l} mm to the side`);
        return out;
      }
    }
  }
  return out;
}
