// The Present view (`#/present`): a layout made for sharing the tab on a call. One large viewport that
// follows the robot, the figures a watcher wants in large type, the robot's camera as a picture in the
// picture, a "view only" mark — and no controls at all: nothing here sends anything to the robot.
//
// It is its own tab (the Interface's Present button opens it), fed by the Interface's core worker over
// the view feed (runtime/view-feed.ts), so it keeps moving while the Interface's window is hidden or
// minimised; it draws on its own animation frames.
import type { PageHandle } from '../../app/routes';
import { VIEW_FEED_CHANNEL, type ViewScene } from '../../runtime/view-feed';
import { h } from '../dom';
import { loadBundled, loadOwn, type FloorPlan } from '../interface/maps';
import { ViewFeedClient } from '../interface/viewport/view-feed-client';
import { follow, wheelFactor, type Camera } from '../interface/viewport/camera';
import { drawExploration, drawGrid, drawHeat, drawObjects, drawPhysical, type Scene } from '../interface/viewport/layers';
import { presentFigures, statusLine, type Figure, type PresentFigures } from './figures';
import { PresentCamera } from './pip';

const DEFAULT_ROOM_MM = 10_000;
const GRID_MM = 1000;
/** The floor span the view shows across its shorter side at first: a room's worth around the robot.
 * The mouse wheel changes it (1.5–60 m), the one thing a presenter may adjust; nothing else takes input. */
const VIEW_SPAN_MM = 6000;
const SPAN_RANGE_MM = [1500, 60_000] as const;

export function mount(host: HTMLElement): PageHandle {
  const view = new PresentView(host);
  return { show: () => view.show(), hide: () => view.hide() };
}

type FigureKey = keyof PresentFigures;
const ORDER: FigureKey[] = ['battery', 'speed', 'mode', 'task', 'coverage', 'elapsed'];

class PresentView {
  private readonly client: ViewFeedClient;
  private readonly canvas = h('canvas', { class: 'present-canvas', 'aria-label': 'The robot on its floor plan' });
  private readonly status = h('div', { class: 'present-status', id: 'present-status' });
  private readonly cards = new Map<FigureKey, { root: HTMLElement; value: HTMLElement; detail: HTMLElement; bar: HTMLElement | null }>();
  private readonly pip: PresentCamera;
  private camera: Camera = { cx_mm: DEFAULT_ROOM_MM / 2, cy_mm: DEFAULT_ROOM_MM / 2, px_per_mm: 0.1, width_px: 300, height_px: 200 };
  private centred = false;
  private span_mm = VIEW_SPAN_MM;
  private plan: FloorPlan | null = null;
  private planFor = -1;
  private raf = 0;
  private visible = false;
  /** Frames this view drew (the e2e test and the benchmark compare them with the display's rate). */
  private drawn = 0;

  constructor(host: HTMLElement) {
    this.client = new ViewFeedClient(new BroadcastChannel(VIEW_FEED_CHANNEL), (w, hgt) => Object.assign(h('canvas'), { width: w, height: hgt }), () => performance.now());
    this.client.onScene = (s) => void this.loadPlan(s);
    const figures = h('div', { class: 'present-figures' });
    for (const key of ORDER) {
      const value = h('div', { class: 'figure-value' });
      const detail = h('div', { class: 'figure-detail' });
      const bar = key === 'task' ? h('div', { class: 'figure-bar' }, h('div', { class: 'figure-bar-fill' })) : null;
      const root = h('div', { class: 'figure', 'data-figure': key }, h('div', { class: 'figure-label' }), value, ...(bar ? [bar] : []), detail);
      figures.append(root);
      this.cards.set(key, { root, value, detail, bar });
    }
    const stage = h('div', { class: 'present-stage' }, this.canvas);
    this.pip = new PresentCamera(document, stage);
    stage.append(h('div', { class: 'present-mark', id: 'view-only' }, h('span', { class: 'present-mark-badge' }, 'VIEW ONLY'), this.status));
    host.replaceChildren(h('div', { class: 'present', id: 'present' }, stage, figures));
    new ResizeObserver(() => this.resize()).observe(stage);
    this.canvas.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        const px = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
        this.span_mm = Math.min(SPAN_RANGE_MM[1], Math.max(SPAN_RANGE_MM[0], this.span_mm / wheelFactor(px)));
      },
      { passive: false },
    );
    // No button here, but the keys stop the robot as in every window that shows it (Space, Escape).
    window.addEventListener('keydown', (e) => {
      if (!this.visible || (e.code !== 'Space' && e.code !== 'Escape')) return;
      e.preventDefault();
      if (!e.repeat) this.client.estop();
    });
    if (import.meta.env.DEV || import.meta.env.MODE === 'test') window.__emssPresent = this.debugHook();
  }

  show(): void {
    document.body.classList.add('presenting');
    this.visible = true;
    this.pip.start();
    cancelAnimationFrame(this.raf);
    this.raf = requestAnimationFrame(() => this.frame());
  }

  hide(): void {
    document.body.classList.remove('presenting');
    this.visible = false;
    this.pip.stop();
    cancelAnimationFrame(this.raf);
  }

  private frame(): void {
    if (!this.visible) return;
    this.client.pull();
    this.draw();
    this.renderFigures();
    this.drawn += 1;
    this.raf = requestAnimationFrame(() => this.frame());
  }

  private scene(): Scene {
    const c = this.client;
    const p = this.plan;
    const s = c.live ? c.snapshot : null;
    return {
      grid_mm: GRID_MM,
      width_mm: p ? p.width_px * p.mm_per_px : DEFAULT_ROOM_MM,
      height_mm: p ? p.height_px * p.mm_per_px : DEFAULT_ROOM_MM,
      physical: p ? { image: p.image, mm_per_px: p.mm_per_px } : null,
      heat: c.heat,
      exploration: c.exploration,
      tracked: s?.pose ?? null,
      truth: null, // the emulator's truth is the Interface's; the watcher sees what the robot believes
      path_mm: c.trail,
      nav_points_mm: [],
      curves_mm: [],
      known_base: s?.home_base ?? null,
    };
  }

  private draw(): void {
    const s = this.scene();
    const cam = this.camera;
    cam.px_per_mm = Math.min(cam.width_px, cam.height_px) / this.span_mm;
    if (s.tracked) {
      // Centred on the robot at once, then followed: re-centred when it leaves the middle of the view.
      this.camera = this.centred ? follow(cam, s.tracked.x_mm, s.tracked.y_mm, 0.4) : { ...cam, cx_mm: s.tracked.x_mm, cy_mm: s.tracked.y_mm };
      this.centred = true;
    }
    const ctx = this.canvas.getContext('2d')!;
    const dpr = this.canvas.width / Math.max(1, this.camera.width_px);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0b1015';
    ctx.fillRect(0, 0, this.camera.width_px, this.camera.height_px);
    drawPhysical(ctx, this.camera, s);
    drawExploration(ctx, this.camera, s);
    drawHeat(ctx, this.camera, s);
    drawGrid(ctx, this.camera, s);
    drawObjects(ctx, this.camera, s);
  }

  private renderFigures(): void {
    const c = this.client;
    const input = { link: c.link, live: c.live, snapshot: c.snapshot, task: c.task, mapped_m2: c.mappedM2, session_ms: c.session_ms };
    const f = presentFigures(input);
    for (const key of ORDER) {
      const card = this.cards.get(key)!;
      const fig: Figure = f[key];
      setText(card.root.firstElementChild as HTMLElement, fig.label);
      setText(card.value, fig.value);
      setText(card.detail, fig.detail);
      if (card.root.dataset.tone !== fig.tone) card.root.dataset.tone = fig.tone;
      if (card.bar) {
        const p = f.task.progress;
        card.bar.hidden = p === null;
        (card.bar.firstElementChild as HTMLElement).style.width = `${Math.round((p ?? 0) * 100)}%`;
      }
    }
    setText(this.status, statusLine(input));
  }

  private async loadPlan(scene: ViewScene): Promise<void> {
    this.planFor = scene.version;
    const m = scene.map;
    if (!m) {
      this.plan = null;
      return;
    }
    try {
      const plan =
        m.kind === 'bundled'
          ? await loadBundled({ name: m.name, file: m.file, mm_per_px: m.mm_per_px, start_x_mm: 0, start_y_mm: 0 })
          : await loadOwn(new File([m.png.slice()], m.name, { type: 'image/png' }), m.mm_per_px, null);
      if (this.planFor === scene.version) this.plan = plan;
    } catch {
      this.plan = null; // the view still shows the robot's own maps
    }
  }

  private resize(): void {
    const holder = this.canvas.parentElement!;
    const w = Math.max(50, holder.clientWidth);
    const hgt = Math.max(50, holder.clientHeight);
    const dpr = window.devicePixelRatio || 1;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(hgt * dpr);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${hgt}px`;
    this.camera = { ...this.camera, width_px: w, height_px: hgt };
  }

  /** What the e2e tests and the browser benchmark read (development builds and tests only). */
  debugHook() {
    return {
      drawn: () => this.drawn,
      received: () => this.client.framesReceived,
      live: () => this.client.live,
      /** The pose the view draws the robot at. */
      pose: () => this.scene().tracked,
      plan: () => this.plan?.name ?? null,
      estopped: () => this.client.snapshot?.emergency_stop === true,
      span_mm: () => this.span_mm,
      /** The Core's sensor frames (15 ms each) in the last frame received. */
      coreFrames: () => this.client.snapshot?.frames ?? 0,
      pip: () => this.pip.state(),
    };
  }
}

function setText(e: HTMLElement, text: string): void {
  if (e.textContent !== text) e.textContent = text;
}

declare global {
  interface Window {
    /** The Present view's test handle: development builds and tests only. */
    __emssPresent?: ReturnType<PresentView['debugHook']>;
  }
}
