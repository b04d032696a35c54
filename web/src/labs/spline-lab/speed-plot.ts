// Left/right wheel speed over ticks, with the target speed and the Create's ±500 mm/s limit marked.
import { PALETTE } from './palette';

export const WHEEL_LIMIT_MM_S = 500;

export interface PlotBox {
  left: number;
  top: number;
  width: number;
  height: number;
}

export interface PlotAxes {
  box: PlotBox;
  ticks: number;
  y_min_mm_s: number;
  y_max_mm_s: number;
  y_step_mm_s: number;
}

/** A 1-2-5 step that gives about `target` divisions over `span`. */
export function niceStep(span: number, target = 5): number {
  if (!(span > 0)) return 1;
  const raw = span / target;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const f = raw / mag;
  return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * mag;
}

/**
 * Axes that always show the +500 mm/s limit (so "how close to the limit" reads at a glance) and
 * reach down to 0 or to the most negative speed (an inner wheel reversing on a tight turn).
 */
export function plotAxes(speeds: readonly (readonly [number, number])[], w: number, h: number): PlotAxes {
  let lo = 0;
  let hi = WHEEL_LIMIT_MM_S;
  for (const [l, r] of speeds) {
    lo = Math.min(lo, l, r);
    hi = Math.max(hi, l, r);
  }
  const step = niceStep(hi - lo, 4);
  const y_min_mm_s = Math.floor(lo / step) * step;
  const y_max_mm_s = Math.ceil((hi + step * 0.2) / step) * step;
  const box = { left: 56, top: 10, width: Math.max(10, w - 56 - 14), height: Math.max(10, h - 10 - 30) };
  return { box, ticks: Math.max(1, speeds.length), y_min_mm_s, y_max_mm_s, y_step_mm_s: step };
}

export function xOf(a: PlotAxes, tick: number): number {
  return a.box.left + (a.ticks <= 1 ? 0 : (tick / (a.ticks - 1)) * a.box.width);
}

export function yOf(a: PlotAxes, v_mm_s: number): number {
  return a.box.top + (1 - (v_mm_s - a.y_min_mm_s) / (a.y_max_mm_s - a.y_min_mm_s)) * a.box.height;
}

/** The tick under a canvas x position, or null outside the plot. */
export function tickAt(a: PlotAxes, x_px: number): number | null {
  if (x_px < a.box.left - 4 || x_px > a.box.left + a.box.width + 4 || a.ticks < 1) return null;
  const t = Math.round(((x_px - a.box.left) / a.box.width) * (a.ticks - 1));
  return Math.max(0, Math.min(a.ticks - 1, t));
}

export interface PlotState {
  speeds: readonly (readonly [number, number])[];
  target_speed_mm_s: number;
  interval_ms: number;
  /** Highlighted tick (hover or playback), or null. */
  tick: number | null;
}

export function drawSpeedPlot(ctx: CanvasRenderingContext2D, w: number, h: number, s: PlotState): PlotAxes {
  const a = plotAxes(s.speeds, w, h);
  const { box } = a;
  ctx.fillStyle = PALETTE.background;
  ctx.fillRect(0, 0, w, h);
  ctx.fillStyle = PALETTE.floor;
  ctx.fillRect(box.left, box.top, box.width, box.height);

  ctx.font = '11px system-ui, sans-serif';
  ctx.lineWidth = 1;
  ctx.textBaseline = 'middle';
  ctx.textAlign = 'right';
  for (let v = a.y_min_mm_s; v <= a.y_max_mm_s + 1e-9; v += a.y_step_mm_s) {
    const y = Math.round(yOf(a, v)) + 0.5;
    ctx.strokeStyle = v === 0 ? PALETTE.label : PALETTE.gridMajor;
    hline(ctx, box.left, box.left + box.width, y);
    ctx.fillStyle = PALETTE.label;
    ctx.fillText(String(v), box.left - 6, y);
  }
  ctx.save();
  ctx.translate(12, box.top + box.height / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textAlign = 'center';
  ctx.fillText('wheel speed (mm/s)', 0, 0);
  ctx.restore();

  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  const tickStep = Math.max(1, niceStep(a.ticks - 1, 8));
  for (let t = 0; t <= a.ticks - 1; t += tickStep) {
    const x = Math.round(xOf(a, t)) + 0.5;
    ctx.strokeStyle = PALETTE.gridMinor;
    ctx.beginPath();
    ctx.moveTo(x, box.top);
    ctx.lineTo(x, box.top + box.height);
    ctx.stroke();
    ctx.fillStyle = PALETTE.label;
    ctx.fillText(String(t), x, box.top + box.height + 4);
  }
  ctx.textAlign = 'right';
  ctx.fillText(`tick (1 tick = ${s.interval_ms} ms)`, box.left + box.width, box.top + box.height + 17);
  ctx.textAlign = 'start';

  ctx.setLineDash([6, 4]);
  ctx.strokeStyle = PALETTE.limit;
  for (const v of [WHEEL_LIMIT_MM_S, -WHEEL_LIMIT_MM_S]) {
    if (v >= a.y_min_mm_s && v <= a.y_max_mm_s) hline(ctx, box.left, box.left + box.width, Math.round(yOf(a, v)) + 0.5);
  }
  ctx.strokeStyle = PALETTE.target;
  ctx.globalAlpha = 0.6;
  hline(ctx, box.left, box.left + box.width, Math.round(yOf(a, s.target_speed_mm_s)) + 0.5);
  ctx.globalAlpha = 1;
  ctx.setLineDash([]);

  if (s.speeds.length > 0) {
    series(ctx, a, s.speeds, 0, PALETTE.left);
    series(ctx, a, s.speeds, 1, PALETTE.right);
  }
  if (s.tick !== null && s.tick >= 0 && s.tick < s.speeds.length) {
    const x = Math.round(xOf(a, s.tick)) + 0.5;
    ctx.strokeStyle = PALETTE.selected;
    ctx.beginPath();
    ctx.moveTo(x, box.top);
    ctx.lineTo(x, box.top + box.height);
    ctx.stroke();
    const [l, r] = s.speeds[s.tick]!;
    const text = `tick ${s.tick} · t = ${((s.tick * s.interval_ms) / 1000).toFixed(1)} s · left ${l.toFixed(1)} · right ${r.toFixed(1)} mm/s`;
    ctx.font = '12px system-ui, sans-serif';
    ctx.textBaseline = 'top';
    const tw = ctx.measureText(text).width;
    const tx = Math.min(Math.max(box.left + 4, x + 8), box.left + box.width - tw - 8);
    ctx.fillStyle = 'rgba(14, 19, 24, 0.85)';
    ctx.fillRect(tx - 4, box.top + 4, tw + 8, 18);
    ctx.fillStyle = PALETTE.waypoint;
    ctx.fillText(text, tx, box.top + 7);
  }
  return a;
}

function series(ctx: CanvasRenderingContext2D, a: PlotAxes, speeds: readonly (readonly [number, number])[], side: 0 | 1, colour: string): void {
  ctx.strokeStyle = colour;
  ctx.lineWidth = 2;
  ctx.lineJoin = 'round';
  ctx.beginPath();
  speeds.forEach((s, t) => {
    const x = xOf(a, t);
    const y = yOf(a, s[side]);
    if (t === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  if (speeds.length === 1) ctx.lineTo(a.box.left + a.box.width, yOf(a, speeds[0]![side]));
  ctx.stroke();
}

function hline(ctx: CanvasRenderingContext2D, x0: number, x1: number, y: number): void {
  ctx.beginPath();
  ctx.moveTo(x0, y);
  ctx.lineTo(x1, y);
  ctx.stroke();
}
