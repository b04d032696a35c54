// Draws the floor view: grid, way points, navigation curve, wheel curves, wheel nodes, robot.
// Drawing only: every coordinate comes from the core's answer or the user's way points.
import type { PointMm, SplineLabResult } from '../../core/spline-lab';
import { PALETTE } from './palette';
import type { Rect, ViewTransform } from './view';

export const ROBOT_RADIUS_MM = 165;
/** Way point marker radius, CSS px. */
export const WAYPOINT_RADIUS_PX = 8;

export interface SceneState {
  world: Rect;
  points: readonly PointMm[];
  result: SplineLabResult | null;
  selected: number;
  hovered: number;
  /** Tick whose robot pose is drawn (speed-plot hover or playback), or null. */
  tick: number | null;
}

export function drawScene(ctx: CanvasRenderingContext2D, w: number, h: number, view: ViewTransform, s: SceneState): void {
  ctx.fillStyle = PALETTE.background;
  ctx.fillRect(0, 0, w, h);
  drawFloor(ctx, view, s.world);
  if (s.result) {
    drawRobot(ctx, view, s.result, 0, false);
    polyline(ctx, view, s.result.left, PALETTE.left, 1.5);
    polyline(ctx, view, s.result.right, PALETTE.right, 1.5);
    nodes(ctx, view, s.result.left_nodes, PALETTE.left);
    nodes(ctx, view, s.result.right_nodes, PALETTE.right);
    polyline(ctx, view, s.result.curve, PALETTE.curve, 2.5);
  }
  drawWayPoints(ctx, view, s);
  if (s.result && s.tick !== null) drawRobot(ctx, view, s.result, s.tick, true);
}

function drawFloor(ctx: CanvasRenderingContext2D, view: ViewTransform, world: Rect): void {
  const [x0, y0] = view.toCanvas(world.x_mm, world.y_mm);
  const [x1, y1] = view.toCanvas(world.x_mm + world.width_mm, world.y_mm + world.height_mm);
  ctx.fillStyle = PALETTE.floor;
  ctx.fillRect(x0, y0, x1 - x0, y1 - y0);
  ctx.lineWidth = 1;
  // Grid every 100 mm when that is at least 8 px apart, bold every metre, labelled in metres.
  const minorStep = view.px(100) >= 8 ? 100 : 500;
  for (let x = Math.ceil(world.x_mm / minorStep) * minorStep; x <= world.x_mm + world.width_mm; x += minorStep) {
    ctx.strokeStyle = x % 1000 === 0 ? PALETTE.gridMajor : PALETTE.gridMinor;
    const [cx] = view.toCanvas(x, 0);
    line(ctx, Math.round(cx) + 0.5, y0, Math.round(cx) + 0.5, y1);
  }
  for (let y = Math.ceil(world.y_mm / minorStep) * minorStep; y <= world.y_mm + world.height_mm; y += minorStep) {
    ctx.strokeStyle = y % 1000 === 0 ? PALETTE.gridMajor : PALETTE.gridMinor;
    const [, cy] = view.toCanvas(0, y);
    line(ctx, x0, Math.round(cy) + 0.5, x1, Math.round(cy) + 0.5);
  }
  ctx.fillStyle = PALETTE.label;
  ctx.font = '11px system-ui, sans-serif';
  ctx.textBaseline = 'top';
  for (let x = Math.ceil(world.x_mm / 1000) * 1000; x <= world.x_mm + world.width_mm; x += 1000) {
    const [cx] = view.toCanvas(x, 0);
    ctx.fillText(`${x / 1000} m`, cx + 3, y0 + 3);
  }
  for (let y = Math.ceil(world.y_mm / 1000) * 1000 || 1000; y <= world.y_mm + world.height_mm; y += 1000) {
    const [, cy] = view.toCanvas(0, y);
    ctx.fillText(`${y / 1000} m`, x0 + 3, cy + 3);
  }
}

function polyline(ctx: CanvasRenderingContext2D, view: ViewTransform, pts: readonly PointMm[], colour: string, width: number): void {
  if (pts.length < 2) return;
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  ctx.lineJoin = 'round';
  ctx.lineCap = 'round';
  ctx.beginPath();
  for (let i = 0; i < pts.length; i++) {
    const [x, y] = view.toCanvas(pts[i]![0], pts[i]![1]);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  }
  ctx.stroke();
}

function nodes(ctx: CanvasRenderingContext2D, view: ViewTransform, pts: readonly PointMm[], colour: string): void {
  // Dots shrink when nodes crowd together, so that the curve stays readable at high node counts.
  const spacing = pts.length > 1 ? view.px(Math.hypot(pts[1]![0] - pts[0]![0], pts[1]![1] - pts[0]![1])) : 10;
  const r = Math.max(1, Math.min(2.5, spacing / 3));
  ctx.fillStyle = colour;
  ctx.beginPath();
  for (const p of pts) {
    const [x, y] = view.toCanvas(p[0], p[1]);
    ctx.moveTo(x + r, y);
    ctx.arc(x, y, r, 0, 2 * Math.PI);
  }
  ctx.fill();
}

function drawWayPoints(ctx: CanvasRenderingContext2D, view: ViewTransform, s: SceneState): void {
  ctx.font = 'bold 10px system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  s.points.forEach((p, i) => {
    const [x, y] = view.toCanvas(p[0], p[1]);
    ctx.beginPath();
    ctx.arc(x, y, WAYPOINT_RADIUS_PX, 0, 2 * Math.PI);
    ctx.fillStyle = PALETTE.waypoint;
    ctx.fill();
    if (i === s.selected || i === s.hovered) {
      ctx.lineWidth = i === s.selected ? 3 : 2;
      ctx.strokeStyle = PALETTE.selected;
      ctx.stroke();
    }
    ctx.fillStyle = PALETTE.waypointText;
    ctx.fillText(String(i + 1), x, y + 0.5);
  });
  ctx.textAlign = 'start';
}

/**
 * The Create's footprint at a tick: centred between the two wheel nodes, facing perpendicular to
 * the axle. With y down, the robot's left is left_of(θ) = (−sin θ, −cos θ) and forward is
 * (cos θ, −sin θ) = (−left.y, left.x).
 */
function drawRobot(ctx: CanvasRenderingContext2D, view: ViewTransform, r: SplineLabResult, tick: number, solid: boolean): void {
  const n = Math.min(r.left_nodes.length, r.right_nodes.length);
  if (n === 0) return;
  const k = Math.max(0, Math.min(n - 1, Math.round(tick)));
  const L = r.left_nodes[k]!;
  const R = r.right_nodes[k]!;
  const cx_mm = (L[0] + R[0]) / 2;
  const cy_mm = (L[1] + R[1]) / 2;
  const lx = L[0] - R[0];
  const ly = L[1] - R[1];
  const len = Math.hypot(lx, ly) || 1;
  const fx = -ly / len;
  const fy = lx / len;
  const [cx, cy] = view.toCanvas(cx_mm, cy_mm);
  const radius = view.px(ROBOT_RADIUS_MM);
  ctx.save();
  ctx.lineWidth = solid ? 2 : 1;
  ctx.strokeStyle = solid ? PALETTE.selected : PALETTE.robot;
  ctx.setLineDash(solid ? [] : [4, 4]);
  ctx.beginPath();
  ctx.arc(cx, cy, radius, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.beginPath();
  ctx.moveTo(cx, cy);
  ctx.lineTo(cx + fx * radius, cy + fy * radius);
  ctx.stroke();
  ctx.restore();
}

function line(ctx: CanvasRenderingContext2D, x0: number, y0: number, x1: number, y1: number): void {
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.stroke();
}
