// Joystick arithmetic (report 5.3.8.2): two yokes in [-1, 1] (x = turn, y = forward), an exclusive-yoke
// mode where only the larger one counts, and acceleration/deceleration so the robot starts and stops gently.

export interface Yokes {
  x: number;
  y: number;
}

/** A pointer offset from the widget centre (pixels, screen y down) to yokes; up on screen is forward. */
export function yokesFromOffset(dx_px: number, dy_px: number, radius_px: number, exclusive: boolean): Yokes {
  let x = dx_px / radius_px;
  let y = -dy_px / radius_px;
  const r = Math.hypot(x, y);
  if (r > 1) {
    x /= r;
    y /= r;
  }
  return exclusive ? exclusiveOf({ x, y }) : { x: clean(x), y: clean(y) };
}

/** Only the yoke moved further from centre survives; a tie keeps forward, the safer one to understand. */
export function exclusiveOf(v: Yokes): Yokes {
  return Math.abs(v.x) > Math.abs(v.y) ? { x: clean(v.x), y: 0 } : { x: 0, y: clean(v.y) };
}

/** Small stick noise around the centre is no command (gamepads rest at ±0.05 or so). */
export function deadzone(v: number, zone: number): number {
  if (Math.abs(v) <= zone) return 0;
  return (Math.sign(v) * (Math.abs(v) - zone)) / (1 - zone);
}

export interface RampSettings {
  /** Yoke units per second while moving away from centre. */
  accel_per_s: number;
  /** Yoke units per second while moving back towards centre (or across it). */
  decel_per_s: number;
}

/** Move one yoke from `current` toward `target` within dt, limited by the acceleration or deceleration. */
export function rampAxis(current: number, target: number, dt_s: number, s: RampSettings): number {
  if (current === target) return target;
  const speedingUp = Math.abs(target) > Math.abs(current) && Math.sign(target) * Math.sign(current) >= 0;
  const rate = speedingUp ? s.accel_per_s : s.decel_per_s;
  if (!(rate > 0) || !Number.isFinite(rate)) return target; // 0 or ∞ means "no ramp"
  const step = rate * dt_s;
  return Math.abs(target - current) <= step ? target : current + Math.sign(target - current) * step;
}

export function ramp(current: Yokes, target: Yokes, dt_s: number, s: RampSettings): Yokes {
  return { x: rampAxis(current.x, target.x, dt_s, s), y: rampAxis(current.y, target.y, dt_s, s) };
}

/** Held keys to a target: arrows or WASD; opposite keys cancel. */
export function yokesFromKeys(held: ReadonlySet<string>): Yokes {
  const k = (...names: string[]): number => (names.some((n) => held.has(n)) ? 1 : 0);
  return {
    x: k('ArrowRight', 'KeyD') - k('ArrowLeft', 'KeyA'),
    y: k('ArrowUp', 'KeyW') - k('ArrowDown', 'KeyS'),
  };
}

function clean(v: number): number {
  return Object.is(v, -0) ? 0 : v;
}
