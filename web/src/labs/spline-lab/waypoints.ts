// The user's way points (mm, floor frame) and the editing operations the canvas maps mouse input to.
import type { PointMm } from '../../core/spline-lab';

export class WayPoints {
  private pts: [number, number][] = [];

  get points(): readonly PointMm[] {
    return this.pts;
  }

  get length(): number {
    return this.pts.length;
  }

  /** Appends a way point; returns its index. */
  add(x_mm: number, y_mm: number): number {
    this.pts.push([x_mm, y_mm]);
    return this.pts.length - 1;
  }

  move(index: number, x_mm: number, y_mm: number): void {
    if (index >= 0 && index < this.pts.length) this.pts[index] = [x_mm, y_mm];
  }

  /** Removes the way point at `index`; out-of-range indices are ignored. Returns whether one was removed. */
  remove(index: number): boolean {
    if (index < 0 || index >= this.pts.length) return false;
    this.pts.splice(index, 1);
    return true;
  }

  replace(points: readonly PointMm[]): void {
    this.pts = points.map((p) => [p[0], p[1]]);
  }

  clear(): void {
    this.pts = [];
  }

  /**
   * The way point nearest to (x, y) within `radius_mm`, or -1. On overlapping points the later one
   * wins, because it is drawn on top and so is the one the user sees under the pointer.
   */
  hit(x_mm: number, y_mm: number, radius_mm: number): number {
    let best = -1;
    let bestD2 = radius_mm * radius_mm;
    for (let i = 0; i < this.pts.length; i++) {
      const [px, py] = this.pts[i]!;
      const d2 = (px - x_mm) ** 2 + (py - y_mm) ** 2;
      if (d2 <= bestD2) {
        best = i;
        bestD2 = d2;
      }
    }
    return best;
  }
}
