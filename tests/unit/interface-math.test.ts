import { describe, expect, it } from 'vitest';
import { fit, follow, pan, scaleBar, toFloor, toScreen, wheelFactor, zoomAt, type Camera } from '../../web/src/ui/interface/viewport/camera';
import { deadzone, exclusiveOf, ramp, rampAxis, yokesFromKeys, yokesFromOffset } from '../../web/src/ui/interface/drive/yoke';
import { ByteRate, hexRows } from '../../web/src/ui/interface/panels/hex';
import { flatten, unitOf } from '../../web/src/ui/interface/panels/sensors';
import { formatEntry } from '../../web/src/ui/interface/panels/history';

const cam: Camera = { cx_mm: 1000, cy_mm: 2000, px_per_mm: 0.1, width_px: 800, height_px: 600 };

describe('viewport camera', () => {
  it('maps the centre to the middle of the canvas and round-trips', () => {
    expect(toScreen(cam, 1000, 2000)).toEqual([400, 300]);
    // 1 m right and 1 m down in the floor frame is 100 px right and 100 px down (y down, no flip).
    expect(toScreen(cam, 2000, 3000)).toEqual([500, 400]);
    const [x, y] = toFloor(cam, 123, 456);
    const [sx, sy] = toScreen(cam, x, y);
    expect(sx).toBeCloseTo(123, 9);
    expect(sy).toBeCloseTo(456, 9);
  });

  it('dragging moves the floor with the pointer', () => {
    const before = toFloor(cam, 300, 200);
    const moved = pan(cam, 50, -20);
    const [sx, sy] = toScreen(moved, before[0], before[1]);
    expect(sx).toBeCloseTo(350, 9);
    expect(sy).toBeCloseTo(180, 9);
  });

  it('wheel zoom keeps the floor point under the cursor fixed', () => {
    for (const f of [0.5, 1.7, wheelFactor(-300)]) {
      const under = toFloor(cam, 640, 90);
      const z = zoomAt(cam, f, 640, 90);
      expect(z.px_per_mm).toBeCloseTo(cam.px_per_mm * f, 12);
      const [sx, sy] = toScreen(z, under[0], under[1]);
      expect(sx).toBeCloseTo(640, 6);
      expect(sy).toBeCloseTo(90, 6);
    }
    expect(wheelFactor(-100)).toBeCloseTo(1.2, 12);
    expect(wheelFactor(100)).toBeCloseTo(1 / 1.2, 12);
  });

  it('fit shows the whole map', () => {
    const f = fit(cam, 5650, 5200, 0);
    expect(f.px_per_mm).toBeCloseTo(Math.min(800 / 5650, 600 / 5200), 12);
    const [x0, y0] = toScreen(f, 0, 0);
    const [x1, y1] = toScreen(f, 5650, 5200);
    expect(x0).toBeGreaterThanOrEqual(-1e-9);
    expect(y0).toBeGreaterThanOrEqual(-1e-9);
    expect(x1).toBeLessThanOrEqual(800 + 1e-9);
    expect(y1).toBeLessThanOrEqual(600 + 1e-9);
  });

  it('follow re-centres only when the robot leaves the middle of the view', () => {
    expect(follow(cam, 1100, 2050)).toBe(cam);
    const f = follow(cam, 4500, 2000); // 350 px right of centre, outside the middle half
    expect([f.cx_mm, f.cy_mm]).toEqual([4500, 2000]);
  });

  it('the scale bar is a 1-2-5 length in metres that fits', () => {
    expect(scaleBar(0.1, 150)).toEqual({ length_mm: 1000, length_px: 100, label: '1 m' });
    expect(scaleBar(0.1, 250).label).toBe('2 m');
    expect(scaleBar(0.01, 120)).toMatchObject({ length_mm: 10000, label: '10 m' });
    expect(scaleBar(1, 120)).toMatchObject({ length_mm: 100, label: '0.1 m' });
    for (const s of [0.003, 0.07, 0.5, 3]) {
      const b = scaleBar(s, 120);
      expect(b.length_px).toBeLessThanOrEqual(120);
      expect(b.length_px).toBeGreaterThan(120 / 2.5 - 1e-9); // never shorter than the next step down
    }
  });
});

describe('joystick yokes', () => {
  it('up on the screen is forward, right is turn right, and the stick is clamped to the disc', () => {
    expect(yokesFromOffset(0, -50, 50, false)).toEqual({ x: 0, y: 1 });
    expect(yokesFromOffset(25, 0, 50, false)).toEqual({ x: 0.5, y: 0 });
    const c = yokesFromOffset(100, 100, 50, false);
    expect(Math.hypot(c.x, c.y)).toBeCloseTo(1, 12);
    expect(c.x).toBeCloseTo(Math.SQRT1_2, 12);
    expect(c.y).toBeCloseTo(-Math.SQRT1_2, 12);
  });

  it('exclusive yokes keep only the larger one', () => {
    expect(yokesFromOffset(30, -10, 50, true)).toEqual({ x: 0.6, y: 0 });
    expect(yokesFromOffset(-10, -30, 50, true)).toEqual({ x: 0, y: 0.6 });
    expect(exclusiveOf({ x: 0.5, y: -0.5 })).toEqual({ x: 0, y: -0.5 });
  });

  it('acceleration and deceleration limit how fast a yoke moves', () => {
    const s = { accel_per_s: 2, decel_per_s: 4 };
    expect(rampAxis(0, 1, 0.1, s)).toBeCloseTo(0.2, 12); // speeding up at 2/s
    expect(rampAxis(1, 0, 0.1, s)).toBeCloseTo(0.6, 12); // slowing down at 4/s
    expect(rampAxis(0.5, -1, 0.1, s)).toBeCloseTo(0.1, 12); // reversing first decelerates
    expect(rampAxis(0.95, 1, 0.1, s)).toBe(1); // no overshoot
    // Held for 0.5 s at 2/s from rest: exactly full.
    let y = { x: 0, y: 0 };
    for (let i = 0; i < 50; i++) y = ramp(y, { x: 0, y: 1 }, 0.01, s);
    expect(y.y).toBeCloseTo(1, 9);
    expect(rampAxis(0, 1, 0.1, { accel_per_s: 0, decel_per_s: 0 })).toBe(1);
  });

  it('keys: arrows and WASD, opposite keys cancel; gamepad deadzone', () => {
    expect(yokesFromKeys(new Set(['ArrowUp']))).toEqual({ x: 0, y: 1 });
    expect(yokesFromKeys(new Set(['KeyS', 'KeyA']))).toEqual({ x: -1, y: -1 });
    expect(yokesFromKeys(new Set(['ArrowLeft', 'ArrowRight']))).toEqual({ x: 0, y: 0 });
    expect(deadzone(0.05, 0.1)).toBe(0);
    expect(deadzone(1, 0.1)).toBe(1);
    expect(deadzone(-0.55, 0.1)).toBeCloseTo(-0.5, 12);
  });
});

describe('serial panel helpers', () => {
  it('hex rows of 16 bytes', () => {
    const rows = hexRows([...Array(18).keys()].map((i) => i * 15));
    expect(rows).toEqual(['00 0f 1e 2d 3c 4b 5a 69 78 87 96 a5 b4 c3 d2 e1', 'f0 ff']);
  });

  it('byte rate over the window', () => {
    const r = new ByteRate(2000);
    r.add(0, 0);
    r.add(1000, 5760); // 57600 baud is 5760 bytes/s at 8N1
    expect(r.perSecond()).toBe(5760);
    r.add(4000, 5760);
    expect(r.perSecond()).toBe(0);
  });
});

describe('sensor and history panel helpers', () => {
  it('units come from the name suffixes', () => {
    expect(unitOf('velocity_mm_s')).toBe('mm/s');
    expect(unitOf('distance_mm')).toBe('mm');
    expect(unitOf('angle_deg')).toBe('°');
    expect(unitOf('voltage_mv')).toBe('mV');
    expect(unitOf('current_ma')).toBe('mA');
    expect(unitOf('charge_mah')).toBe('mAh');
    expect(unitOf('temperature_c')).toBe('°C');
    expect(unitOf('bump_left')).toBe('');
  });

  it('nested packets flatten to dotted keys', () => {
    expect(flatten({ bumps: { left: true, right: false }, distance_mm: -3, oi_mode: 'Safe', list: [1], none: null })).toEqual({
      'bumps.left': true,
      'bumps.right': false,
      distance_mm: -3,
      oi_mode: 'Safe',
    });
  });

  it('history lines carry the time in seconds and the level', () => {
    expect(formatEntry({ time_ms: 1234.5, level: 'collision', message: 'bump left' })).toBe('    1.234 s  COLLISION bump left');
    const wall = new Date(2026, 0, 2, 3, 4, 5, 67).getTime();
    expect(formatEntry({ time_ms: 0, wall_ms: wall, level: 'info', source: 'core', message: 'ready' })).toBe('03:04:05.067  INFO      [core] ready');
  });
});
