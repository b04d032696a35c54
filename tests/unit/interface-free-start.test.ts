import { describe, expect, it } from 'vitest';
import { freeStart } from '../../web/src/ui/interface/free-start';

function plan(w: number, h: number, wall: (x: number, y: number) => boolean): Uint8Array {
  const rgba = new Uint8Array(w * h * 4);
  for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) if (wall(x, y)) rgba[(y * w + x) * 4 + 3] = 255;
  return rgba;
}

describe('start pose on an own floor plan', () => {
  it('an empty walled room: the centre, with the half-width as clearance', () => {
    const w = 41;
    const rgba = plan(w, w, (x, y) => x === 0 || y === 0 || x === w - 1 || y === w - 1);
    const s = freeStart(rgba, w, w, 10)!;
    expect(s.x_mm).toBe(205);
    expect(s.y_mm).toBe(205);
    expect(s.clearance_mm).toBeCloseTo(200, -1); // 20 px to the wall pixels at 10 mm/px
  });

  it('avoids a pillar in the middle: the start is in the larger free part, not in the wall', () => {
    const w = 60;
    const h = 30;
    // A wall block over the centre, from x 20 to 34: the widest open space is right of it.
    const rgba = plan(w, h, (x) => x >= 20 && x <= 34);
    const s = freeStart(rgba, w, h, 50)!;
    const px = Math.floor(s.x_mm / 50);
    expect(px < 20 || px > 34).toBe(true);
    expect(px).toBeGreaterThan(34);
    expect(rgba[(Math.floor(s.y_mm / 50) * w + px) * 4 + 3]).toBe(0);
  });

  it('an all-wall image has no start', () => {
    expect(freeStart(plan(5, 5, () => true), 5, 5, 10)).toBeNull();
  });
});
