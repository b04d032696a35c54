// One canvas viewport with its toolbar: layer toggles, follow (auto focus), Find Robot, Fit, Pop out.
// It owns only its camera; the scene comes from the page's model, so several viewports (also in other
// windows) show one robot.
import { centreOn, fit, follow, pan, scaleBar, wheelFactor, zoomAt, type Camera } from './camera';
import { drawExploration, drawGrid, drawHeat, drawObjects, drawPhysical, drawScaleBar, type Scene } from './layers';
import type { ViewportTools } from './tools';
import { btn, checkbox, hIn } from '../../dom';

export type LayerName = 'grid' | 'physical' | 'exploration' | 'heat' | 'objects';
export const LAYERS: { name: LayerName; label: string }[] = [
  { name: 'grid', label: 'Grid' },
  { name: 'physical', label: 'Physical' },
  { name: 'exploration', label: 'Exploration' },
  { name: 'heat', label: 'Heat map' },
  { name: 'objects', label: 'Objects' },
];

export interface ViewportOptions {
  title: string;
  onPopOut?: (v: Viewport) => void;
  onClose?: (v: Viewport) => void;
  /** Nav Point / Task / Env Info tools (web/src/ui/editors/viewport-tools.ts). */
  tools?: ViewportTools;
  /** A layer or Follow was switched by the user (the Interface saves its layout, layout.ts). */
  onChange?: (v: Viewport) => void;
}

export class Viewport {
  readonly root: HTMLElement;
  readonly canvas: HTMLCanvasElement;
  camera: Camera = { cx_mm: 0, cy_mm: 0, px_per_mm: 0.1, width_px: 300, height_px: 200 };
  readonly layers: Record<LayerName, boolean> = { grid: true, physical: true, exploration: true, heat: true, objects: true };
  following = true;
  /** Draw times of recent frames, ms (the browser benchmark reads these). */
  readonly frameMs: number[] = [];
  private fitted = false;
  private fittedFor = 0;
  /** Until the user pans or zooms, a resize re-fits the map (the first layout comes after the first frame). */
  private userMoved = false;
  private drag: { id: number; x: number; y: number } | null = null;
  private readonly followBox: HTMLInputElement;
  private readonly physicalBox: HTMLInputElement;
  private readonly layerBoxes = new Map<LayerName, HTMLInputElement>();
  private readonly observer: ResizeObserver;
  private readonly tools: ViewportTools | undefined;

  constructor(
    readonly doc: Document,
    private readonly scene: () => Scene,
    opts: ViewportOptions,
  ) {
    this.root = hIn(doc, 'section', { class: 'viewport' });
    const bar = hIn(doc, 'div', { class: 'viewport-toolbar' });
    bar.append(hIn(doc, 'strong', {}, opts.title));
    const box = (label: string, on: boolean, change: (on: boolean) => void): HTMLInputElement => {
      const c = checkbox(doc, label, on, change);
      bar.append(c.label);
      return c.box;
    };
    const button = (label: string, click: () => void): HTMLButtonElement => bar.appendChild(btn(label, click, {}, doc));
    for (const { name, label } of LAYERS) {
      const b = box(label, this.layers[name], (on) => {
        this.layers[name] = on;
        opts.onChange?.(this);
      });
      b.dataset.layer = name;
      this.layerBoxes.set(name, b);
      if (name === 'physical') this.physicalBox = b;
    }
    this.physicalBox ??= hIn(doc, 'input');
    this.followBox = box('Follow', true, (on) => {
      this.following = on;
      opts.onChange?.(this);
    });
    this.followBox.dataset.follow = '';
    button('Find Robot', () => this.findRobot());
    this.tools = opts.tools;
    button('Fit map', () => this.fitMap());
    if (opts.onPopOut) button('Pop out', () => opts.onPopOut!(this));
    if (opts.onClose) button('✕', () => opts.onClose!(this)).title = 'Close this viewport';
    this.canvas = hIn(doc, 'canvas', { class: 'viewport-canvas' });
    this.canvas.style.touchAction = 'none';
    const holder = hIn(doc, 'div', { class: 'viewport-holder' });
    holder.append(this.canvas);
    this.root.append(bar, holder);
    this.tools?.attach(this, bar);
    this.listen();
    const View = doc.defaultView!;
    this.observer = new View.ResizeObserver(() => this.resize());
    this.observer.observe(holder);
  }

  dispose(): void {
    this.observer.disconnect();
    this.root.remove();
  }

  /** Layers and Follow as a saved layout or another viewport has them (a pop-out starts as its origin). */
  setView(layers: Partial<Record<LayerName, boolean>>, following: boolean): void {
    for (const { name } of LAYERS) {
      const on = layers[name];
      if (typeof on !== 'boolean') continue;
      this.layers[name] = on;
      this.layerBoxes.get(name)!.checked = on;
    }
    this.setFollow(following);
  }

  findRobot(): void {
    const s = this.scene();
    const p = s.tracked ?? s.truth;
    if (!p) return;
    this.camera = centreOn(this.camera, p.x_mm, p.y_mm);
    if (this.camera.px_per_mm < 0.05) this.camera = { ...this.camera, px_per_mm: 0.1 };
    this.setFollow(true);
  }

  fitMap(): void {
    const s = this.scene();
    this.camera = fit(this.camera, s.width_mm, s.height_mm);
    this.fitted = true;
    this.fittedFor = s.width_mm * 1e6 + s.height_mm;
  }

  /** Draw one frame (called from the owning window's requestAnimationFrame). */
  frame(): void {
    const t0 = performance.now();
    const s = this.scene();
    // A new floor (another map) is fitted once, whatever the user did on the previous one.
    if ((!this.fitted || this.fittedFor !== s.width_mm * 1e6 + s.height_mm) && s.width_mm > 0) this.fitMap();
    const p = s.tracked;
    if (this.following && p) this.camera = follow(this.camera, p.x_mm, p.y_mm);
    this.physicalBox.disabled = !s.physical;
    const ctx = this.canvas.getContext('2d')!;
    const dpr = this.canvas.width / Math.max(1, this.camera.width_px);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0b1015';
    ctx.fillRect(0, 0, this.camera.width_px, this.camera.height_px);
    if (this.layers.physical) drawPhysical(ctx, this.camera, s);
    // Under the heat map: the heat's trail and red spots stay readable on top of the robot's map.
    if (this.layers.exploration) drawExploration(ctx, this.camera, s);
    if (this.layers.heat) drawHeat(ctx, this.camera, s);
    if (this.layers.grid) drawGrid(ctx, this.camera, s);
    if (this.layers.objects) drawObjects(ctx, this.camera, s);
    this.tools?.draw(ctx, this);
    drawScaleBar(ctx, this.camera, scaleBar(this.camera.px_per_mm, Math.min(160, this.camera.width_px / 3)));
    this.frameMs.push(performance.now() - t0);
    if (this.frameMs.length > 600) this.frameMs.splice(0, this.frameMs.length - 600);
  }

  private setFollow(on: boolean): void {
    this.following = on;
    this.followBox.checked = on;
  }

  private resize(): void {
    const holder = this.canvas.parentElement!;
    const w = Math.max(50, holder.clientWidth);
    const h = Math.max(50, holder.clientHeight);
    const dpr = this.doc.defaultView?.devicePixelRatio ?? 1;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.camera = { ...this.camera, width_px: w, height_px: h };
    if (!this.userMoved) this.fitted = false;
  }

  private listen(): void {
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (this.tools?.pointerDown(this, e)) return;
      this.drag = { id: e.pointerId, x: e.clientX, y: e.clientY };
      c.setPointerCapture(e.pointerId);
    });
    c.addEventListener('pointermove', (e) => {
      if (this.tools?.pointerMove(this, e)) return;
      if (!this.drag || this.drag.id !== e.pointerId) return;
      const dx = e.clientX - this.drag.x;
      const dy = e.clientY - this.drag.y;
      if (dx || dy) {
        this.setFollow(false); // the user took the camera
        this.userMoved = true;
      }
      this.camera = pan(this.camera, dx, dy);
      this.drag = { id: e.pointerId, x: e.clientX, y: e.clientY };
    });
    const end = (e: PointerEvent): void => {
      if (this.tools?.pointerUp(this, e)) return;
      if (this.drag?.id === e.pointerId) this.drag = null;
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        this.userMoved = true;
        const r = c.getBoundingClientRect();
        const px = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
        this.camera = zoomAt(this.camera, wheelFactor(px), e.clientX - r.left, e.clientY - r.top);
      },
      { passive: false },
    );
  }
}
