// Floor (mm) ↔ canvas (CSS px) mapping. The floor frame is x right, y down, like the canvas, so the
// mapping is a uniform scale plus an offset: no flip, and the robot's left is "up" when it faces +x.

export interface Rect {
  x_mm: number;
  y_mm: number;
  width_mm: number;
  height_mm: number;
}

/** The Spline Lab's floor: 4 m × 2.8 m, room for a few metres of path at a scale where 129 mm shows. */
export const LAB_WORLD: Rect = { x_mm: 0, y_mm: 0, width_mm: 4000, height_mm: 2800 };

export class ViewTransform {
  constructor(
    /** CSS pixels per millimetre. */
    readonly scale_px_per_mm: number,
    /** Canvas position of the floor origin (0 mm, 0 mm). */
    readonly origin_x_px: number,
    readonly origin_y_px: number,
  ) {}

  /** The largest scale that shows all of `world` inside a canvas of the given size, centred, with a margin. */
  static fit(world: Rect, width_px: number, height_px: number, margin_px = 24): ViewTransform {
    const usableW = Math.max(1, width_px - 2 * margin_px);
    const usableH = Math.max(1, height_px - 2 * margin_px);
    const scale = Math.min(usableW / world.width_mm, usableH / world.height_mm);
    const ox = (width_px - world.width_mm * scale) / 2 - world.x_mm * scale;
    const oy = (height_px - world.height_mm * scale) / 2 - world.y_mm * scale;
    return new ViewTransform(scale, ox, oy);
  }

  toCanvas(x_mm: number, y_mm: number): [number, number] {
    return [this.origin_x_px + x_mm * this.scale_px_per_mm, this.origin_y_px + y_mm * this.scale_px_per_mm];
  }

  toFloor(x_px: number, y_px: number): [number, number] {
    return [(x_px - this.origin_x_px) / this.scale_px_per_mm, (y_px - this.origin_y_px) / this.scale_px_per_mm];
  }

  /** A length on the floor in CSS pixels. */
  px(length_mm: number): number {
    return length_mm * this.scale_px_per_mm;
  }
}

/** Keeps a point inside the floor rectangle (the user cannot drag a way point off the floor). */
export function clampToRect(x_mm: number, y_mm: number, r: Rect): [number, number] {
  return [Math.min(r.x_mm + r.width_mm, Math.max(r.x_mm, x_mm)), Math.min(r.y_mm + r.height_mm, Math.max(r.y_mm, y_mm))];
}
