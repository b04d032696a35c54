// The viewport's view of the floor: a centre in floor millimetres and a scale in screen pixels per mm.
// The floor frame is the image frame (x right, y down), so no axis flips here.

export const MIN_PX_PER_MM = 0.002; // a 250 m wide floor fits 500 px
export const MAX_PX_PER_MM = 4; // a 1 mm cell is 4 px

export interface Camera {
  cx_mm: number;
  cy_mm: number;
  px_per_mm: number;
  width_px: number;
  height_px: number;
}

export function toScreen(c: Camera, x_mm: number, y_mm: number): [number, number] {
  return [(x_mm - c.cx_mm) * c.px_per_mm + c.width_px / 2, (y_mm - c.cy_mm) * c.px_per_mm + c.height_px / 2];
}

export function toFloor(c: Camera, sx: number, sy: number): [number, number] {
  return [(sx - c.width_px / 2) / c.px_per_mm + c.cx_mm, (sy - c.height_px / 2) / c.px_per_mm + c.cy_mm];
}

/** Dragging by (dx, dy) screen pixels moves the floor with the pointer. */
export function pan(c: Camera, dx_px: number, dy_px: number): Camera {
  return { ...c, cx_mm: c.cx_mm - dx_px / c.px_per_mm, cy_mm: c.cy_mm - dy_px / c.px_per_mm };
}

/** Zoom by `factor` keeping the floor point under the cursor (sx, sy) under the cursor. */
export function zoomAt(c: Camera, factor: number, sx: number, sy: number): Camera {
  const s = clamp(c.px_per_mm * factor, MIN_PX_PER_MM, MAX_PX_PER_MM);
  const [fx, fy] = toFloor(c, sx, sy);
  // Solve (fx - cx')·s + w/2 = sx for cx'.
  return { ...c, px_per_mm: s, cx_mm: fx - (sx - c.width_px / 2) / s, cy_mm: fy - (sy - c.height_px / 2) / s };
}

/** Wheel delta (pixels, as DOM deltaMode 0) to a zoom factor: 100 px of wheel ≈ ×1.2. */
export function wheelFactor(deltaY_px: number): number {
  return Math.pow(1.2, -deltaY_px / 100);
}

export function centreOn(c: Camera, x_mm: number, y_mm: number): Camera {
  return { ...c, cx_mm: x_mm, cy_mm: y_mm };
}

/** Show the rectangle [0, w_mm] × [0, h_mm] whole, with a margin. */
export function fit(c: Camera, w_mm: number, h_mm: number, margin = 0.05): Camera {
  const s = clamp(Math.min(c.width_px / w_mm, c.height_px / h_mm) * (1 - 2 * margin), MIN_PX_PER_MM, MAX_PX_PER_MM);
  return { ...c, px_per_mm: s, cx_mm: w_mm / 2, cy_mm: h_mm / 2 };
}

/**
 * Follow mode: re-centre only when the robot leaves the middle `keep` share of the view, so the picture
 * does not swim with every millimetre of odometry.
 */
export function follow(c: Camera, x_mm: number, y_mm: number, keep = 0.5): Camera {
  const [sx, sy] = toScreen(c, x_mm, y_mm);
  const mx = (c.width_px * (1 - keep)) / 2;
  const my = (c.height_px * (1 - keep)) / 2;
  if (sx >= mx && sx <= c.width_px - mx && sy >= my && sy <= c.height_px - my) return c;
  return centreOn(c, x_mm, y_mm);
}

export interface ScaleBar {
  length_mm: number;
  length_px: number;
  label: string;
}

/** The longest 1-2-5 × 10^k length that fits in `max_px`, labelled in metres (or mm when short). */
export function scaleBar(px_per_mm: number, max_px: number): ScaleBar {
  const maxMm = max_px / px_per_mm;
  let best = 1;
  for (let exp = -1; exp <= 7; exp++) {
    for (const m of [1, 2, 5]) {
      const len = m * Math.pow(10, exp);
      if (len <= maxMm) best = len;
    }
  }
  const label = best >= 1000 ? `${+(best / 1000).toPrecision(3)} m` : best >= 10 ? `${+(best / 1000).toFixed(3)} m` : `${best} mm`;
  return { length_mm: best, length_px: best * px_per_mm, label };
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, v));
}
