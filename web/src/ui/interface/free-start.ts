// Where to put the emulated robot on a user's own floor plan: the open pixel farthest from any wall
// (ties: nearest the image centre). A two-pass chamfer distance transform, O(pixels), no allocation per pixel.
import type { Pose } from '../../core/types';

/** alpha 255 = wall (the project's map convention); `null` when the plan has no open pixel at all. */
export function freeStart(rgba: Uint8Array | Uint8ClampedArray, width_px: number, height_px: number, mm_per_px: number): (Pose & { clearance_mm: number }) | null {
  const n = width_px * height_px;
  const INF = 1 << 29;
  const d = new Int32Array(n);
  for (let i = 0; i < n; i++) d[i] = rgba[i * 4 + 3] === 255 ? 0 : INF;
  // Chamfer 3-4: orthogonal steps cost 3, diagonal 4 (≈ 3·√2), so d/3 approximates pixels of distance.
  for (let y = 0; y < height_px; y++) {
    for (let x = 0; x < width_px; x++) {
      const i = y * width_px + x;
      let v = d[i]!;
      if (x > 0) v = Math.min(v, d[i - 1]! + 3);
      if (y > 0) {
        v = Math.min(v, d[i - width_px]! + 3);
        if (x > 0) v = Math.min(v, d[i - width_px - 1]! + 4);
        if (x < width_px - 1) v = Math.min(v, d[i - width_px + 1]! + 4);
      }
      d[i] = v;
    }
  }
  for (let y = height_px - 1; y >= 0; y--) {
    for (let x = width_px - 1; x >= 0; x--) {
      const i = y * width_px + x;
      let v = d[i]!;
      if (x < width_px - 1) v = Math.min(v, d[i + 1]! + 3);
      if (y < height_px - 1) {
        v = Math.min(v, d[i + width_px]! + 3);
        if (x < width_px - 1) v = Math.min(v, d[i + width_px + 1]! + 4);
        if (x > 0) v = Math.min(v, d[i + width_px - 1]! + 4);
      }
      d[i] = v;
    }
  }
  // The image border counts as a wall too: the robot must not start at the edge of the world.
  let best = -1;
  let bestD = 0;
  let bestC = Infinity;
  const cx = width_px / 2;
  const cy = height_px / 2;
  for (let y = 0; y < height_px; y++) {
    for (let x = 0; x < width_px; x++) {
      const i = y * width_px + x;
      const edge = 3 * Math.min(x + 1, y + 1, width_px - x, height_px - y);
      const v = Math.min(d[i]!, edge);
      if (v === 0 || v >= INF) continue;
      const c = (x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2;
      if (v > bestD || (v === bestD && c < bestC)) {
        best = i;
        bestD = v;
        bestC = c;
      }
    }
  }
  if (best < 0) return null;
  const x = best % width_px;
  const y = Math.floor(best / width_px);
  return { x_mm: (x + 0.5) * mm_per_px, y_mm: (y + 0.5) * mm_per_px, heading_deg: 0, clearance_mm: (bestD / 3) * mm_per_px };
}
