// Spline Lab (report 5.4.5, "Spline Test"): the user places way points on a floor; the core computes
// the navigation curve, the left/right wheel curves, the wheel nodes and the wheel speed per tick;
// this page draws them. No spline maths happens here.
import { renderError, errorMessage } from '../app/error-panel';
import type { PageHandle } from '../app/routes';
import { loadCore } from '../core/load';
import { SplineLabCore, type PointMm, type SplineLabResult, type SplineLabSettings } from '../core/spline-lab';
import { buildControls } from './spline-lab/controls';
import { HiDpiCanvas } from './spline-lab/hidpi-canvas';
import { buildLegend, buildReadouts } from './spline-lab/readouts';
import { drawScene, WAYPOINT_RADIUS_PX } from './spline-lab/scene';
import { drawSpeedPlot, tickAt, type PlotAxes } from './spline-lab/speed-plot';
import { clampToRect, LAB_WORLD as WORLD, ViewTransform } from './spline-lab/view';
import { WayPoints } from './spline-lab/waypoints';
import { PALETTE } from './spline-lab/palette';
import { h } from '../ui/dom';


const EXAMPLE_PATH: PointMm[] = [
  [500, 2200],
  [1200, 900],
  [2100, 1900],
  [3000, 800],
  [3500, 1500],
];

export async function mount(host: HTMLElement): Promise<PageHandle> {
  host.classList.add('spline-lab');
  host.replaceChildren(
    h('div', { class: 'lab-main' }, h('div', { class: 'lab-floor', 'data-testid': 'floor' }), h('div', { class: 'lab-plot', 'data-testid': 'speed-plot' })),
    h(
      'aside',
      { class: 'lab-side' },
      h('h1', {}, 'Spline Lab'),
      h('p', { class: 'lab-help' }, 'Click the floor to add way points, drag them to move, right-click (or ', h('kbd', {}, 'Delete'),
        ') to remove. Hover the speed plot to see the robot at that tick.'),
      h('div', { class: 'lab-slot-controls' }),
      h(
        'div',
        { class: 'lab-buttons' },
        h('button', { type: 'button', 'data-action': 'example' }, 'Example path'),
        h('button', { type: 'button', 'data-action': 'clear' }, 'Clear'),
        h('button', { type: 'button', 'data-action': 'play', class: 'primary' }, '▶ Play'),
      ),
      h('p', { class: 'lab-status', role: 'status', 'data-state': 'hint' }),
      h('div', { class: 'lab-slot-readouts' }),
      h('div', { class: 'lab-slot-legend' }),
    ),
  );

  let lab: SplineLabCore;
  try {
    lab = new SplineLabCore(await loadCore());
  } catch (error) {
    host.classList.remove('spline-lab');
    renderError(host, {
      title: 'The Spline Lab cannot start: the emss core (WebAssembly) did not load',
      error,
      hint: 'Reload the page once the core is rebuilt; the browser console has the details.',
    });
    return {};
  }
  return new SplineLabPage(host, lab).handle();
}

class SplineLabPage {
  private readonly points = new WayPoints();
  private settings: SplineLabSettings;
  private result: SplineLabResult | null = null;
  private computeMs: number | null = null;
  private selected = -1;
  private hovered = -1;
  private dragging = -1;
  private plotTick: number | null = null;
  private playStart: number | null = null;
  private playTick: number | null = null;
  private active = true;
  private needsCompute = true;
  private frameQueued = false;
  private view: ViewTransform;
  private axes: PlotAxes | null = null;

  private readonly floor: HiDpiCanvas;
  private readonly plot: HiDpiCanvas;
  private readonly status: HTMLElement;
  private readonly readouts = buildReadouts();
  private readonly playButton: HTMLButtonElement;

  constructor(
    private readonly host: HTMLElement,
    private readonly lab: SplineLabCore,
  ) {
    const controls = buildControls((s) => {
      this.settings = s;
      this.recompute();
    });
    this.settings = controls.settings();
    host.querySelector('.lab-slot-controls')!.replaceWith(controls.element);
    host.querySelector('.lab-slot-readouts')!.replaceWith(this.readouts.element);
    host.querySelector('.lab-slot-legend')!.replaceWith(buildLegend());
    this.status = host.querySelector('.lab-status')!;
    this.playButton = host.querySelector('[data-action="play"]')!;

    this.floor = new HiDpiCanvas(host.querySelector('.lab-floor')!, () => this.redraw(), 'floor-canvas');
    this.plot = new HiDpiCanvas(host.querySelector('.lab-plot')!, () => this.redraw(), 'plot-canvas');
    this.view = ViewTransform.fit(WORLD, this.floor.width_px, this.floor.height_px);
    this.wireFloor();
    this.wirePlot();
    this.wireButtons();
    window.addEventListener('keydown', (e) => this.onKey(e));
    this.recompute();
  }

  handle(): PageHandle {
    return {
      show: () => {
        this.active = true;
        this.floor.resize();
        this.plot.resize();
        this.redraw();
      },
      hide: () => {
        this.active = false;
        this.stopPlayback();
      },
    };
  }

  // ── input ────────────────────────────────────────────────────────────────────────────────────

  private wireFloor(): void {
    const c = this.floor.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      const [x, y] = this.floorPoint(e);
      const hit = this.hitPoint(e);
      if (hit >= 0) {
        this.selected = hit;
      } else {
        const [cx, cy] = clampToRect(x, y, WORLD);
        this.selected = this.points.add(cx, cy);
      }
      this.dragging = this.selected;
      c.setPointerCapture(e.pointerId);
      this.recompute();
    });
    c.addEventListener('pointermove', (e) => {
      if (this.dragging >= 0) {
        const [x, y] = clampToRect(...this.floorPoint(e), WORLD);
        this.points.move(this.dragging, x, y);
        this.recompute();
        return;
      }
      const hover = this.hitPoint(e);
      if (hover !== this.hovered) {
        this.hovered = hover;
        c.style.cursor = hover >= 0 ? 'grab' : 'crosshair';
        this.redraw();
      }
    });
    const endDrag = (): void => {
      this.dragging = -1;
    };
    c.addEventListener('pointerup', endDrag);
    c.addEventListener('pointercancel', endDrag);
    c.addEventListener('pointerleave', () => {
      if (this.hovered >= 0) {
        this.hovered = -1;
        this.redraw();
      }
    });
    c.addEventListener('contextmenu', (e) => {
      e.preventDefault();
      const hit = this.hitPoint(e);
      if (hit >= 0) this.removePoint(hit);
    });
  }

  private wirePlot(): void {
    const c = this.plot.canvas;
    c.addEventListener('pointermove', (e) => {
      const t = this.axes ? tickAt(this.axes, this.plot.local(e)[0]) : null;
      if (t !== this.plotTick) {
        this.plotTick = t;
        this.redraw();
      }
    });
    c.addEventListener('pointerleave', () => {
      this.plotTick = null;
      this.redraw();
    });
  }

  private wireButtons(): void {
    this.host.querySelector('[data-action="example"]')!.addEventListener('click', () => {
      this.stopPlayback();
      this.points.replace(EXAMPLE_PATH);
      this.selected = -1;
      this.recompute();
    });
    this.host.querySelector('[data-action="clear"]')!.addEventListener('click', () => {
      this.stopPlayback();
      this.points.clear();
      this.selected = -1;
      this.recompute();
    });
    this.playButton.addEventListener('click', () => {
      if (this.playStart !== null) this.stopPlayback();
      else if (this.result) {
        this.playStart = performance.now();
        this.playButton.textContent = '■ Stop';
        this.redraw();
      }
    });
  }

  private onKey(e: KeyboardEvent): void {
    if (!this.active) return;
    const t = e.target as HTMLElement | null;
    if (t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'TEXTAREA')) return;
    if (e.key === 'Delete' || e.key === 'Backspace') {
      e.preventDefault();
      this.removePoint(this.selected >= 0 ? this.selected : this.points.length - 1);
    } else if (e.key === 'Escape') {
      this.selected = -1;
      this.redraw();
    }
  }

  private removePoint(index: number): void {
    if (!this.points.remove(index)) return;
    if (this.selected === index) this.selected = -1;
    else if (this.selected > index) this.selected--;
    this.hovered = -1;
    this.dragging = -1;
    this.recompute();
  }

  private floorPoint(e: MouseEvent): [number, number] {
    return this.view.toFloor(...this.floor.local(e));
  }

  private hitPoint(e: MouseEvent): number {
    const [x, y] = this.floorPoint(e);
    return this.points.hit(x, y, (WAYPOINT_RADIUS_PX + 3) / this.view.scale_px_per_mm);
  }

  // ── compute and draw, at most once per frame ────────────────────────────────────────────────

  private recompute(): void {
    this.needsCompute = true;
    this.redraw();
  }

  private redraw(): void {
    if (this.frameQueued) return;
    this.frameQueued = true;
    requestAnimationFrame((now) => {
      this.frameQueued = false;
      this.frame(now);
    });
  }

  private frame(now: number): void {
    if (this.needsCompute) {
      this.needsCompute = false;
      this.compute();
    }
    if (this.playStart !== null && this.result) {
      // The frame's timestamp can precede the click's performance.now(): never a negative tick.
      this.playTick = Math.max(0, (now - this.playStart) / this.settings.interval_ms);
      if (this.playTick >= this.result.ticks) this.stopPlayback();
      else this.redraw();
    }
    this.draw();
  }

  private compute(): void {
    this.stopPlayback();
    if (this.points.length < 2) {
      this.result = null;
      this.computeMs = null;
      this.setStatus('hint', this.points.length === 0 ? 'Click on the floor to add way points (at least 2).' : 'Add one more way point.');
      return;
    }
    try {
      const t0 = performance.now();
      this.result = this.lab.compute(this.points.points, this.settings);
      this.computeMs = performance.now() - t0;
      this.setStatus('ok', `Path through ${this.points.length} way points.`);
    } catch (error) {
      this.result = null;
      this.computeMs = null;
      this.setStatus('error', errorMessage(error));
    }
  }

  private draw(): void {
    this.view = ViewTransform.fit(WORLD, this.floor.width_px, this.floor.height_px);
    const tick = this.playTick ?? this.plotTick;
    drawScene(this.floor.ctx, this.floor.width_px, this.floor.height_px, this.view, {
      world: WORLD,
      points: this.points.points,
      result: this.result,
      selected: this.selected,
      hovered: this.hovered,
      tick,
    });
    if (this.points.length === 0) this.drawEmptyHint();
    this.axes = drawSpeedPlot(this.plot.ctx, this.plot.width_px, this.plot.height_px, {
      speeds: this.result?.speeds ?? [],
      target_speed_mm_s: this.settings.target_speed_mm_s,
      interval_ms: this.settings.interval_ms,
      tick: tick === null ? null : Math.floor(tick),
    });
    this.readouts.update(this.points.length, this.result, this.settings.interval_ms, this.computeMs);
    this.host.dataset.ticks = String(this.result?.ticks ?? 0);
  }

  private drawEmptyHint(): void {
    const ctx = this.floor.ctx;
    ctx.fillStyle = PALETTE.label;
    ctx.font = '15px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText('Click to add way points', this.floor.width_px / 2, this.floor.height_px / 2);
    ctx.textAlign = 'start';
  }

  private stopPlayback(): void {
    if (this.playStart === null) return;
    this.playStart = null;
    this.playTick = null;
    this.playButton.textContent = '▶ Play';
  }

  private setStatus(state: 'hint' | 'ok' | 'error', text: string): void {
    this.status.dataset.state = state;
    this.status.textContent = text;
  }
}
