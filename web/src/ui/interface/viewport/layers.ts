// The viewport's layers (report 5.3.8.1), each drawn from plain data through the camera: Grid, Physical
// (the emulator's ground truth), Exploration (the robot's own map from the core), Heat map (tiles from the
// core) and Objects (robot, ghost, path, nav points).
import { toScreen, type Camera } from './camera';
import type { HeatStore } from './heat-store';
import type { Pose } from '../../../core/types';
import type { PositionUncertainty } from '../../../core/rust-types/PositionUncertainty';
import { buoySectors, dockedPose, forward } from './home-base';

export type Ctx = CanvasRenderingContext2D;
/** A 2×2 position covariance in the floor frame (x right, y down), mm². */
export interface PositionCov {
  xx: number;
  xy: number;
  yy: number;
}

export const ROBOT_RADIUS_MM = 165;

export interface Scene {
  grid_mm: number;
  /** The floor's extent, mm (the physical map's size, or a default room). */
  width_mm: number;
  height_mm: number;
  physical: { image: CanvasImageSource; mm_per_px: number } | null;
  heat: HeatStore;
  /** The robot's exploration map (odometry frame, drawn like the heat map); absent in older callers. */
  exploration?: HeatStore;
  tracked: Pose | null;
  /** ± how far the tracked heading may be off (the localisation's estimate), deg; drawn as a wedge. */
  tracked_heading_uncertainty_deg?: number | null;
  /** The tracked position's covariance (the scan matcher's), mm²; drawn as its 2σ ellipse. */
  tracked_position_cov_mm2?: PositionCov | null;
  truth: Pose | null;
  path_mm: [number, number][];
  nav_points_mm: [number, number][];
  curves_mm: [number, number][][];
  /** The emulator's Home Base (the truth, floor frame), drawn on the Physical layer. */
  home_base?: Pose | null;
  /** Where the robot believes its base is (the snapshot's `home_base`, robot frame), drawn with the objects. */
  known_base?: Pose | null;
}

/** The colours of the base drawing (the e2e test looks for the emitter's). */
export const BASE_COLOURS = { emitter: '#ffd166', known: '#c77dff', red: 'rgba(239, 71, 111, 0.10)', green: 'rgba(128, 237, 153, 0.10)', field: 'rgba(255, 209, 102, 0.10)' };

export function drawGrid(ctx: Ctx, c: Camera, s: Scene): void {
  // Thin the grid so lines stay at least 8 px apart at any zoom.
  if (!(s.grid_mm > 0)) return; // the grid size (a setting) is not loaded yet
  let step = s.grid_mm;
  while (step * c.px_per_mm < 8) step *= 5;
  const [x0, y0] = [c.cx_mm - c.width_px / 2 / c.px_per_mm, c.cy_mm - c.height_px / 2 / c.px_per_mm];
  const [x1, y1] = [c.cx_mm + c.width_px / 2 / c.px_per_mm, c.cy_mm + c.height_px / 2 / c.px_per_mm];
  ctx.save();
  ctx.strokeStyle = 'rgba(130, 150, 170, 0.22)';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = Math.floor(x0 / step) * step; x <= x1; x += step) {
    const sx = Math.round(toScreen(c, x, 0)[0]) + 0.5;
    ctx.moveTo(sx, 0);
    ctx.lineTo(sx, c.height_px);
  }
  for (let y = Math.floor(y0 / step) * step; y <= y1; y += step) {
    const sy = Math.round(toScreen(c, 0, y)[1]) + 0.5;
    ctx.moveTo(0, sy);
    ctx.lineTo(c.width_px, sy);
  }
  ctx.stroke();
  ctx.restore();
}

export function drawPhysical(ctx: Ctx, c: Camera, s: Scene): void {
  if (!s.physical) return;
  const [sx, sy] = toScreen(c, 0, 0);
  ctx.save();
  ctx.imageSmoothingEnabled = false;
  ctx.fillStyle = 'rgb(24, 32, 40)'; // the floor; walls come from the recoloured plan image
  ctx.fillRect(sx, sy, s.width_mm * c.px_per_mm, s.height_mm * c.px_per_mm);
  ctx.drawImage(s.physical.image, sx, sy, s.width_mm * c.px_per_mm, s.height_mm * c.px_per_mm);
  ctx.restore();
  if (s.home_base) drawHomeBase(ctx, c, s.home_base, false);
}

/**
 * A Home Base: faint buoy sectors (red on the base's left, green on its right) and force field, the
 * beams' centre line, the contacts spot (the robot's outline where it sits docked) and the emitter as
 * a bar across the heading. `known`: the robot's belief, drawn as an outline in another colour.
 */
export function drawHomeBase(ctx: Ctx, c: Camera, base: Pose, known: boolean): void {
  const poly = (pts: [number, number][], fill: string): void => {
    ctx.beginPath();
    pts.forEach(([x, y], i) => {
      const [px, py] = toScreen(c, x, y);
      if (i === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    });
    ctx.closePath();
    ctx.fillStyle = fill;
    ctx.fill();
  };
  const colour = known ? BASE_COLOURS.known : BASE_COLOURS.emitter;
  ctx.save();
  if (!known) {
    const sectors = buoySectors(base);
    poly(sectors.red, BASE_COLOURS.red);
    poly(sectors.green, BASE_COLOURS.green);
    poly(sectors.field, BASE_COLOURS.field);
  }
  const [ex, ey] = toScreen(c, base.x_mm, base.y_mm);
  const [dx, dy] = forward(base.heading_deg);
  // The beams' centre line, 1 m long.
  ctx.setLineDash(known ? [3, 4] : [6, 4]);
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(ex, ey);
  ctx.lineTo(ex + dx * 1000 * c.px_per_mm, ey + dy * 1000 * c.px_per_mm);
  ctx.stroke();
  // The contacts spot: the robot's outline where it sits on them.
  const d = dockedPose(base);
  const [cx, cy] = toScreen(c, d.x_mm, d.y_mm);
  ctx.beginPath();
  ctx.arc(cx, cy, Math.max(ROBOT_RADIUS_MM * c.px_per_mm, 3), 0, 2 * Math.PI);
  ctx.stroke();
  ctx.setLineDash([]);
  // The emitter: a bar 300 mm wide across the heading, at least a few pixels so it shows zoomed out.
  const half = Math.max(150 * c.px_per_mm, 5);
  // The belief is a thin line over the truth, so both show where they agree.
  ctx.lineWidth = known ? 2 : Math.max(60 * c.px_per_mm, 4);
  ctx.strokeStyle = colour;
  ctx.beginPath();
  ctx.moveTo(ex - dy * half, ey + dx * half);
  ctx.lineTo(ex + dy * half, ey - dx * half);
  ctx.stroke();
  ctx.restore();
}

export function drawHeat(ctx: Ctx, c: Camera, s: Scene): void {
  drawTiles(ctx, c, s.heat);
}

/** The robot's map. Unknown cells are transparent, so the floor plan shows where nothing is known yet. */
export function drawExploration(ctx: Ctx, c: Camera, s: Scene): void {
  if (s.exploration) drawTiles(ctx, c, s.exploration);
}

function drawTiles(ctx: Ctx, c: Camera, h: HeatStore): void {
  if (!h.tile_cells) return;
  const tileMm = h.tile_mm;
  const sizePx = tileMm * c.px_per_mm;
  ctx.save();
  ctx.imageSmoothingEnabled = false;
  // Zoomed out (a cell smaller than a pixel): one draw of the atlas instead of one per tile.
  if (h.atlas && sizePx < h.tile_cells) {
    const a = h.atlas;
    const [sx, sy] = toScreen(c, a.col0 * tileMm, a.row0 * tileMm);
    ctx.imageSmoothingEnabled = true; // averaging cells reads better than dropping them
    ctx.drawImage(a.canvas, sx, sy, a.cols * sizePx, a.rows * sizePx);
    ctx.restore();
    return;
  }
  for (const t of h.tiles.values()) {
    const [sx, sy] = toScreen(c, t.col * tileMm, t.row * tileMm);
    if (sx > c.width_px || sy > c.height_px || sx + sizePx < 0 || sy + sizePx < 0) continue;
    ctx.drawImage(t.canvas, sx, sy, sizePx, sizePx);
  }
  ctx.restore();
}

export function drawObjects(ctx: Ctx, c: Camera, s: Scene): void {
  if (s.known_base) drawHomeBase(ctx, c, s.known_base, true);
  ctx.save();
  if (s.path_mm.length > 1) polyline(ctx, c, s.path_mm, 'rgba(76, 201, 240, 0.8)', 1.5);
  for (const curve of s.curves_mm) polyline(ctx, c, curve, 'rgba(160, 60, 200, 0.9)', 2);
  ctx.fillStyle = 'rgb(160, 60, 200)';
  for (const [x, y] of s.nav_points_mm) {
    const [sx, sy] = toScreen(c, x, y);
    ctx.fillRect(sx - 3, sy - 3, 6, 6);
  }
  if (s.truth) robot(ctx, c, s.truth, true);
  if (s.tracked && s.tracked_heading_uncertainty_deg != null) headingWedge(ctx, c, s.tracked, s.tracked_heading_uncertainty_deg);
  if (s.tracked && s.tracked_position_cov_mm2) positionEllipse(ctx, c, s.tracked, s.tracked_position_cov_mm2);
  if (s.tracked) robot(ctx, c, s.tracked, false);
  ctx.restore();
}

/** The tracked heading's uncertainty: a faint wedge of ±`u_deg` ahead of the robot, two radii long. */
export const WEDGE_COLOUR = 'rgba(255, 209, 102, 0.35)';
function headingWedge(ctx: Ctx, c: Camera, p: Pose, u_deg: number): void {
  if (!(u_deg > 0)) return;
  const [sx, sy] = toScreen(c, p.x_mm, p.y_mm);
  const r = Math.max(3 * ROBOT_RADIUS_MM * c.px_per_mm, 12);
  const u = (Math.min(u_deg, 90) * Math.PI) / 180;
  // Canvas angles run clockwise (y down); headings counter-clockwise on screen.
  const th = (-p.heading_deg * Math.PI) / 180;
  ctx.beginPath();
  ctx.moveTo(sx, sy);
  ctx.arc(sx, sy, r, th - u, th + u);
  ctx.closePath();
  ctx.fillStyle = WEDGE_COLOUR;
  ctx.fill();
}

/** Half-axes (mm) and the major axis's angle (rad, screen frame: y down) of the 2σ ellipse of a 2×2
 * covariance; null when it is not one (negative or not finite). */
export function ellipseOf(cov: PositionCov): { a_mm: number; b_mm: number; angle_rad: number } | null {
  const { xx, xy, yy } = cov;
  if (![xx, xy, yy].every(Number.isFinite) || xx < 0 || yy < 0) return null;
  const mid = (xx + yy) / 2;
  const half = Math.sqrt(((xx - yy) / 2) ** 2 + xy * xy);
  const [l1, l2] = [mid + half, Math.max(mid - half, 0)];
  return { a_mm: 2 * Math.sqrt(l1), b_mm: 2 * Math.sqrt(l2), angle_rad: 0.5 * Math.atan2(2 * xy, xx - yy) };
}

/** A status's position uncertainty (the scan matcher's, the particle cloud's or the wall landmarks'), for the scene. */
export function positionCov(u: PositionUncertainty | null | undefined): PositionCov | null {
  return u ? { xx: u.sd_x_mm ** 2, xy: u.cov_xy_mm2, yy: u.sd_y_mm ** 2 } : null;
}

export const ELLIPSE_COLOUR = 'rgba(255, 209, 102, 0.8)';
/** The tracked position's uncertainty: its 2σ ellipse (x right, y down, the floor frame's axes). */
function positionEllipse(ctx: Ctx, c: Camera, p: Pose, cov: PositionCov): void {
  const e = ellipseOf(cov);
  if (!e) return;
  const [sx, sy] = toScreen(c, p.x_mm, p.y_mm);
  ctx.beginPath();
  ctx.ellipse(sx, sy, Math.max(e.a_mm * c.px_per_mm, 2), Math.max(e.b_mm * c.px_per_mm, 2), e.angle_rad, 0, 2 * Math.PI);
  ctx.strokeStyle = ELLIPSE_COLOUR;
  ctx.lineWidth = 1.5;
  ctx.stroke();
}

/** The robot as a disc with a heading line; heading θ faces (cos θ, −sin θ) on screen (y down). */
function robot(ctx: Ctx, c: Camera, p: Pose, ghost: boolean): void {
  const [sx, sy] = toScreen(c, p.x_mm, p.y_mm);
  const r = Math.max(ROBOT_RADIUS_MM * c.px_per_mm, 4);
  const th = (p.heading_deg * Math.PI) / 180;
  ctx.beginPath();
  ctx.arc(sx, sy, r, 0, 2 * Math.PI);
  if (ghost) {
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = 'rgba(230, 230, 230, 0.9)';
    ctx.lineWidth = 1.5;
    ctx.stroke();
    ctx.setLineDash([]);
  } else {
    ctx.fillStyle = 'rgba(76, 150, 240, 0.6)';
    ctx.fill();
    ctx.strokeStyle = 'rgb(10, 50, 120)';
    ctx.lineWidth = 2;
    ctx.stroke();
  }
  ctx.beginPath();
  ctx.moveTo(sx, sy);
  ctx.lineTo(sx + Math.cos(th) * r, sy - Math.sin(th) * r);
  ctx.strokeStyle = ghost ? 'rgba(230,230,230,0.9)' : 'rgb(255, 255, 255)';
  ctx.lineWidth = 2;
  ctx.stroke();
}

/** A line through floor points (mm), drawn in screen pixels of the camera. */
export function polyline(ctx: Ctx, c: Camera, pts: [number, number][], color: string, width: number): void {
  ctx.beginPath();
  pts.forEach(([x, y], i) => {
    const [sx, sy] = toScreen(c, x, y);
    if (i === 0) ctx.moveTo(sx, sy);
    else ctx.lineTo(sx, sy);
  });
  ctx.strokeStyle = color;
  ctx.lineWidth = width;
  ctx.stroke();
}

export function drawScaleBar(ctx: Ctx, c: Camera, bar: { length_px: number; label: string }): void {
  const x = 12;
  const y = c.height_px - 14;
  ctx.save();
  ctx.fillStyle = 'rgba(10,14,18,0.75)';
  ctx.fillRect(x - 6, y - 20, bar.length_px + 12 + 40, 28);
  ctx.strokeStyle = '#dbe3ea';
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x, y - 5);
  ctx.lineTo(x, y);
  ctx.lineTo(x + bar.length_px, y);
  ctx.lineTo(x + bar.length_px, y - 5);
  ctx.stroke();
  ctx.fillStyle = '#dbe3ea';
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillText(bar.label, x + 2, y - 8);
  ctx.restore();
}
