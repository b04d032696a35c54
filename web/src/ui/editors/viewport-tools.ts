// The viewport's toolbar actions (report 5.3.8.1) beyond pan/zoom: Nav Point (click to add way points,
// drag to move them, the navigation curve follows live), Task (click to queue a Straight Path Move
// there), Environment Info (what the maps hold under the cursor). Find Robot is the viewport's own.
// Place Home Base (click to put the base's emitter down with the heading field's beam direction, or
// press and drag to point the beams). The viewport calls in through `ViewportTools`; the nav points
// are one list shared by every viewport.
import { toFloor, toScreen, type Camera } from '../interface/viewport/camera';
import { drawHomeBase, polyline } from '../interface/viewport/layers';
import { DRAG_MIN_PX, placedBase } from '../interface/viewport/home-base';
import type { Pose } from '../../core/types';
import type { ToolViewport, ViewportTools } from '../interface/viewport/tools';
import { hIn } from '../dom';

export type ToolName = 'pan' | 'nav' | 'task' | 'env' | 'base';
export const TOOLS: { name: ToolName; label: string; title: string }[] = [
  { name: 'pan', label: 'Pan', title: 'Drag to pan, wheel to zoom' },
  { name: 'nav', label: 'Nav Point', title: 'Click to add a way point, drag one to move it, Alt+click to delete it' },
  { name: 'task', label: 'Task', title: 'Click to queue a Straight Path Move to that point' },
  { name: 'env', label: 'Env Info', title: 'Shows the map values under the cursor' },
  { name: 'base', label: 'Place Home Base', title: 'Click to put the Home Base there (beams at the heading field), or press and drag to point its beams' },
];

export interface NavCurve {
  curve: [number, number][];
  left: [number, number][];
  right: [number, number][];
  path_length_mm: number;
}

export interface EnvReading {
  x_mm: number;
  y_mm: number;
  /** Physical map (the emulator's floor plan): wall, floor, or outside / no map. */
  physical: 'wall' | 'floor' | 'outside' | 'no map';
  heat: { open: number; collision: number } | null;
  robot_distance_mm: number | null;
}

export interface ToolDeps {
  /** The curve the Spline Navigation task would plan through the points from the robot's pose. */
  preview(points: [number, number][]): NavCurve;
  /** Queues a Straight Path Move to (x, y) and starts the queue. */
  queueStraightPath(x_mm: number, y_mm: number): void;
  /** Heat under a point (from the core), or null when not connected. */
  heatAt(x_mm: number, y_mm: number): Promise<{ open: number; collision: number } | null>;
  /** The physical map's RGBA (alpha 255 = wall), or null. */
  plan(): { rgba: Uint8Array; width_px: number; height_px: number; mm_per_px: number } | null;
  robot(): { x_mm: number; y_mm: number } | null;
  /** Puts the Home Base at `pose` (the emulator's, and the Core's `home_base.pose`); resolves with a sentence. */
  placeHomeBase(pose: Pose): Promise<string>;
  /** Takes the Home Base away (the emulator's, and clears `home_base.pose`). */
  removeHomeBase(): Promise<string>;
}

/** Pick radius for grabbing a nav point, screen px. */
export const GRAB_PX = 10;
/** A press that moves less than this is a click (Task tool). */
export const CLICK_SLOP_PX = 5;
const ENV_HEAT_EVERY_MS = 120;

/** The shared way points and their curve; `version` counts edits so drawers know to re-plan. */
export class NavPoints {
  points: [number, number][] = [];
  version = 0;
  private listeners = new Set<() => void>();

  onChange(fn: () => void): void {
    this.listeners.add(fn);
  }
  add(x: number, y: number): number {
    this.points.push([x, y]);
    this.changed();
    return this.points.length - 1;
  }
  move(i: number, x: number, y: number): void {
    if (!this.points[i]) return;
    this.points[i] = [x, y];
    this.changed();
  }
  remove(i: number): void {
    if (!this.points[i]) return;
    this.points.splice(i, 1);
    this.changed();
  }
  clear(): void {
    if (!this.points.length) return;
    this.points = [];
    this.changed();
  }
  /** The index of the point within `radius_px` of a screen position, the closest one. */
  pick(c: Camera, sx: number, sy: number, radius_px = GRAB_PX): number | null {
    let best: number | null = null;
    let bestD = radius_px;
    this.points.forEach(([x, y], i) => {
      const [px, py] = toScreen(c, x, y);
      const d = Math.hypot(px - sx, py - sy);
      if (d <= bestD) {
        best = i;
        bestD = d;
      }
    });
    return best;
  }
  private changed(): void {
    this.version++;
    for (const fn of this.listeners) fn();
  }
}

/** The physical map under a floor point: alpha 255 = wall (the project's map convention). */
export function physicalAt(plan: ReturnType<ToolDeps['plan']>, x_mm: number, y_mm: number): EnvReading['physical'] {
  if (!plan) return 'no map';
  const px = Math.floor(x_mm / plan.mm_per_px);
  const py = Math.floor(y_mm / plan.mm_per_px);
  if (px < 0 || py < 0 || px >= plan.width_px || py >= plan.height_px) return 'outside';
  return plan.rgba[(py * plan.width_px + px) * 4 + 3] === 255 ? 'wall' : 'floor';
}

export function envText(r: EnvReading): string {
  const heat = r.heat ? `heat open ${(r.heat.open * 100).toFixed(0)}%, collision ${(r.heat.collision * 100).toFixed(0)}%` : 'heat: not connected';
  const dist = r.robot_distance_mm === null ? '' : ` · ${(r.robot_distance_mm / 1000).toFixed(2)} m from the robot`;
  return `x ${r.x_mm.toFixed(0)} mm, y ${r.y_mm.toFixed(0)} mm · physical: ${r.physical} · ${heat}${dist}`;
}

interface PerViewport {
  tool: ToolName;
  buttons: Map<ToolName, HTMLButtonElement>;
  readout: HTMLElement;
  drag: { id: number; index: number } | null;
  press: { id: number; sx: number; sy: number } | null;
  env: EnvReading | null;
  cursor: [number, number] | null;
  /** The Place Home Base press: where it went down (floor mm, screen px) and where it is now. */
  base: { id: number; sx: number; sy: number; down: [number, number]; at: [number, number]; dragPx: number } | null;
  heading: HTMLInputElement;
  baseGroup: HTMLElement;
}

export class EditorViewportTools implements ViewportTools {
  readonly nav = new NavPoints();
  private curve: NavCurve | null = null;
  private curveError = '';
  private curveFor = -1;
  private curveAtMs = 0;
  private lastHeatMs = 0;
  private readonly views = new WeakMap<ToolViewport, PerViewport>();

  constructor(private readonly deps: ToolDeps) {}

  /** The current curve (re-planned when the points changed, and twice a second as the robot moves). */
  currentCurve(nowMs = performance.now()): NavCurve | null {
    if (this.curveFor !== this.nav.version || nowMs - this.curveAtMs > 500) {
      this.curveFor = this.nav.version;
      this.curveAtMs = nowMs;
      try {
        this.curve = this.nav.points.length ? this.deps.preview(this.nav.points) : null;
        this.curveError = '';
      } catch (e) {
        this.curve = null;
        this.curveError = e instanceof Error ? e.message : String(e);
      }
    }
    return this.curve;
  }

  get error(): string {
    return this.curveError;
  }

  attach(vp: ToolViewport, toolbar: HTMLElement): void {
    const doc = vp.doc;
    const group = hIn(doc, 'span');
    group.className = 'ed-tools';
    group.setAttribute('role', 'radiogroup');
    group.setAttribute('aria-label', 'Viewport tool');
    const buttons = new Map<ToolName, HTMLButtonElement>();
    const heading = hIn(doc, 'input', { type: 'number', min: '-180', max: '180', step: '1', 'aria-label': 'Home Base beam heading (deg)' });
    heading.value = '90';
    heading.dataset.toolField = 'base-heading';
    const removeBase = hIn(doc, 'button', { type: 'button' }, 'Remove base');
    removeBase.dataset.tool = 'remove-base';
    const baseGroup = hIn(doc, 'span', { class: 'ed-base-fields', hidden: '' }, 'beams ', heading, '° ', removeBase);
    const state: PerViewport = { tool: 'pan', buttons, readout: hIn(doc, 'div'), drag: null, press: null, env: null, cursor: null, base: null, heading, baseGroup };
    removeBase.addEventListener('click', () => void this.deps.removeHomeBase().then((text) => (state.readout.textContent = text)));
    for (const t of TOOLS) {
      const b = hIn(doc, 'button');
      b.type = 'button';
      b.textContent = t.label;
      b.title = t.title;
      b.dataset.tool = t.name;
      b.setAttribute('aria-pressed', String(t.name === 'pan'));
      b.addEventListener('click', () => this.select(vp, t.name));
      buttons.set(t.name, b);
      group.append(b);
    }
    const clear = hIn(doc, 'button');
    clear.type = 'button';
    clear.textContent = 'Clear points';
    clear.dataset.tool = 'clear-points';
    clear.addEventListener('click', () => this.nav.clear());
    group.append(clear, baseGroup);
    state.readout.className = 'ed-readout';
    state.readout.dataset.readout = 'env';
    state.readout.textContent = TOOLS[0]!.title;
    toolbar.append(group, state.readout);
    this.views.set(vp, state);
  }

  select(vp: ToolViewport, tool: ToolName): void {
    const s = this.views.get(vp);
    if (!s) return;
    s.tool = tool;
    for (const [n, b] of s.buttons) b.setAttribute('aria-pressed', String(n === tool));
    vp.canvas.style.cursor = tool === 'pan' ? '' : tool === 'env' ? 'help' : 'crosshair';
    s.baseGroup.hidden = tool !== 'base';
    // Always one line of text, so the toolbar never changes height (the canvas would shift under the cursor).
    s.readout.textContent = tool === 'env' ? 'Move the cursor over the map.' : TOOLS.find((t) => t.name === tool)!.title;
  }

  pointerDown(vp: ToolViewport, e: PointerEvent): boolean {
    const s = this.views.get(vp);
    if (!s || (s.tool !== 'nav' && s.tool !== 'task' && s.tool !== 'base')) return false;
    const [sx, sy] = local(vp, e);
    vp.canvas.setPointerCapture?.(e.pointerId);
    if (s.tool === 'base') {
      const at = toFloor(vp.camera, sx, sy);
      s.base = { id: e.pointerId, sx, sy, down: at, at, dragPx: 0 };
      return true;
    }
    if (s.tool === 'task') {
      s.press = { id: e.pointerId, sx, sy };
      return true;
    }
    const hit = this.nav.pick(vp.camera, sx, sy);
    if (hit !== null && e.altKey) {
      this.nav.remove(hit);
      return true;
    }
    const [x, y] = toFloor(vp.camera, sx, sy);
    s.drag = { id: e.pointerId, index: hit ?? this.nav.add(x, y) };
    return true;
  }

  pointerMove(vp: ToolViewport, e: PointerEvent): boolean {
    const s = this.views.get(vp);
    if (!s) return false;
    const [sx, sy] = local(vp, e);
    if (s.drag && s.drag.id === e.pointerId) {
      const [x, y] = toFloor(vp.camera, sx, sy);
      this.nav.move(s.drag.index, x, y);
      return true;
    }
    if (s.base && s.base.id === e.pointerId) {
      s.base.at = toFloor(vp.camera, sx, sy);
      s.base.dragPx = Math.hypot(sx - s.base.sx, sy - s.base.sy);
      return true;
    }
    if (s.tool === 'env') this.updateEnv(vp, s, sx, sy);
    return s.press?.id === e.pointerId;
  }

  pointerUp(vp: ToolViewport, e: PointerEvent): boolean {
    const s = this.views.get(vp);
    if (!s) return false;
    if (s.base?.id === e.pointerId) {
      const b = s.base;
      s.base = null;
      const [sx, sy] = local(vp, e);
      const up = toFloor(vp.camera, sx, sy);
      const dragPx = Math.hypot(sx - b.sx, sy - b.sy);
      const field = Number(s.heading.value);
      if (dragPx < DRAG_MIN_PX && (s.heading.value.trim() === '' || !Number.isFinite(field) || field < -180 || field > 180)) {
        s.readout.textContent = `The beam heading "${s.heading.value}" is not a number in −180…180°: enter one, or press and drag to point the beams.`;
        return true;
      }
      const pose = placedBase(b.down, up, dragPx, field);
      if (dragPx >= DRAG_MIN_PX) s.heading.value = String(pose.heading_deg);
      s.readout.textContent = `Placing the Home Base at x ${pose.x_mm} mm, y ${pose.y_mm} mm, beams at ${pose.heading_deg}°…`;
      void this.deps.placeHomeBase(pose).then((text) => (s.readout.textContent = text));
      return true;
    }
    if (s.drag?.id === e.pointerId) {
      s.drag = null;
      return true;
    }
    if (s.press?.id === e.pointerId) {
      const [sx, sy] = local(vp, e);
      const p = s.press;
      s.press = null;
      if (Math.hypot(sx - p.sx, sy - p.sy) <= CLICK_SLOP_PX) {
        const [x, y] = toFloor(vp.camera, sx, sy);
        this.deps.queueStraightPath(Math.round(x), Math.round(y));
      }
      return true;
    }
    return false;
  }

  private updateEnv(vp: ToolViewport, s: PerViewport, sx: number, sy: number): void {
    const [x, y] = toFloor(vp.camera, sx, sy);
    const robot = this.deps.robot();
    s.cursor = [x, y];
    s.env = {
      x_mm: x,
      y_mm: y,
      physical: physicalAt(this.deps.plan(), x, y),
      heat: s.env?.heat ?? null,
      robot_distance_mm: robot ? Math.hypot(x - robot.x_mm, y - robot.y_mm) : null,
    };
    s.readout.textContent = envText(s.env);
    const now = performance.now();
    if (now - this.lastHeatMs < ENV_HEAT_EVERY_MS) return;
    this.lastHeatMs = now;
    void this.deps.heatAt(x, y).then((heat) => {
      if (!s.env || s.env.x_mm !== x || s.env.y_mm !== y) return;
      s.env.heat = heat;
      s.readout.textContent = envText(s.env);
    });
  }

  draw(ctx: CanvasRenderingContext2D, vp: ToolViewport): void {
    const c = vp.camera;
    const curve = this.currentCurve();
    ctx.save();
    if (curve) {
      polyline(ctx, c, curve.left, 'rgba(255, 190, 90, 0.35)', 1);
      polyline(ctx, c, curve.right, 'rgba(255, 190, 90, 0.35)', 1);
      polyline(ctx, c, curve.curve, 'rgba(255, 170, 40, 0.95)', 2);
    }
    ctx.font = '11px system-ui, sans-serif';
    this.nav.points.forEach(([x, y], i) => {
      const [sx, sy] = toScreen(c, x, y);
      ctx.beginPath();
      ctx.arc(sx, sy, 6, 0, 2 * Math.PI);
      ctx.fillStyle = 'rgb(255, 170, 40)';
      ctx.fill();
      ctx.strokeStyle = '#1b1200';
      ctx.lineWidth = 1.5;
      ctx.stroke();
      ctx.fillStyle = '#ffe3b0';
      ctx.fillText(String(i + 1), sx + 8, sy - 8);
    });
    if (this.curveError && this.nav.points.length) {
      ctx.fillStyle = 'rgba(255, 120, 120, 0.95)';
      ctx.fillText(this.curveError, 10, 16);
    }
    const s = this.views.get(vp);
    if (s?.base) {
      // The base as it would be placed if the press ended here.
      const field = Number(s.heading.value);
      drawHomeBase(ctx, c, placedBase(s.base.down, s.base.at, s.base.dragPx, Number.isFinite(field) ? field : 0), false);
    }
    if (s?.tool === 'env' && s.cursor) {
      const [sx, sy] = toScreen(c, s.cursor[0], s.cursor[1]);
      ctx.strokeStyle = 'rgba(255,255,255,0.7)';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(sx - 8, sy);
      ctx.lineTo(sx + 8, sy);
      ctx.moveTo(sx, sy - 8);
      ctx.lineTo(sx, sy + 8);
      ctx.stroke();
    }
    ctx.restore();
  }
}

function local(vp: ToolViewport, e: PointerEvent): [number, number] {
  const r = vp.canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}
