// Terrain Lab (report 5.4.6, "Terrain Map"): paint cells Obstacle / Discovered / Unknown with the mouse;
// the core floods the height map from the robot's cell, finds the peak, the cut points at the slider's
// level and the sorted, thinned path through them (core-rs/wasm/src/terrain_lab.rs). This page only
// paints: unknown cells red, brighter the higher; the peak yellow; cut points blue; the path green.
import { renderError, errorMessage } from '../app/error-panel';
import type { PageHandle } from '../app/routes';
import { loadCore } from '../core/load';
import { TerrainLabCore, type TerrainResult } from '../core/terrain-lab';
import { h } from '../ui/dom';

const COLS = 48;
const ROWS = 32;

type Kind = 'obstacle' | 'discovered' | 'unknown';
type Tool = Kind | 'robot';
type Cell = [col: number, row: number];

const COLOURS = {
  obstacle: '#3b4a6b',
  discovered: '#1d2a22',
  peak: '#ffd400',
  cut: '#3aa0ff',
  path: '#3ddc84',
  robot: '#ffffff',
  grid: 'rgba(255,255,255,0.06)',
};

/** Unknown cells: red, from dark (height 0/low) to bright (the highest height present). */
export function unknownColour(height: number, maxHeight: number): string {
  const t = maxHeight > 0 ? Math.max(0, Math.min(1, height / maxHeight)) : 0;
  const r = Math.round(70 + 185 * t);
  const g = Math.round(20 + 150 * t * t);
  const b = Math.round(20 + 130 * t * t);
  return `rgb(${r},${g},${b})`;
}

export async function mount(host: HTMLElement): Promise<PageHandle> {
  host.classList.add('terrain-lab');
  const opts = (pairs: [string, string][]): HTMLOptionElement[] => pairs.map(([value, label]) => h('option', { value }, label));
  const row = (...children: (Node | string)[]): HTMLDivElement => h('div', { class: 'field-row' }, ...children);
  const readout = (label: string, key: string): Node[] => [h('dt', {}, label), h('dd', { 'data-readout': key }, '–')];
  host.replaceChildren(
    h('div', { class: 'lab-main' }, h('div', { class: 'lab-floor', 'data-testid': 'terrain' }, h('canvas', { class: 'terrain-canvas floor-canvas' }))),
    h(
      'aside',
      { class: 'lab-side' },
      h('h1', {}, 'Terrain Lab'),
      h('p', { class: 'lab-help' }, 'Paint cells with the mouse. The core floods the height map from the robot (white): ' +
        'unknown cells are red, brighter the higher; the peak is yellow; blue cells are the cut points at the ' +
        'level below; the green line is the sorted, thinned path the Spline Discovery would drive.'),
      row(h('label', {}, 'Paint'), h('select', { 'data-control': 'tool' }, ...opts([['obstacle', 'Obstacle'], ['discovered', 'Discovered'], ['unknown', 'Unknown'], ['robot', 'Robot position']]))),
      row(h('label', { for: 'tl-level' }, 'Cut level'), h('span', { class: 'with-unit' },
        h('input', { id: 'tl-level', 'data-control': 'level', type: 'range', min: '0', max: '30', step: '1', value: '5' }),
        h('span', { class: 'unit', 'data-readout': 'level' }, '5'))),
      row(h('label', { for: 'tl-max' }, 'Max height'), h('input', { id: 'tl-max', 'data-control': 'max', type: 'number', min: '1', max: '500', value: '30' })),
      row(h('label', { for: 'tl-dist' }, 'Cut point distance'), h('span', { class: 'with-unit' },
        h('input', { id: 'tl-dist', 'data-control': 'dist', type: 'number', min: '0', max: '100', step: '0.5', value: '2' }),
        h('span', { class: 'unit' }, 'cells'))),
      row(h('label', { for: 'tl-mode' }, 'Flood'), h('select', { id: 'tl-mode', 'data-control': 'mode' }, ...opts([['report', 'through obstacles (report)'], ['block', 'stops at obstacles']]))),
      h(
        'div',
        { class: 'lab-buttons' },
        h('button', { type: 'button', 'data-action': 'room' }, 'Example room'),
        h('button', { type: 'button', 'data-action': 'clear' }, 'Clear'),
      ),
      h('p', { class: 'lab-status', role: 'status', 'data-state': 'hint' }),
      h('dl', { class: 'readouts' }, ...readout('Peak height', 'peak'), ...readout('Cut points', 'cuts'), ...readout('Path points', 'path'), ...readout('Task level', 'task-level')),
    ),
  );

  let lab: TerrainLabCore;
  try {
    lab = new TerrainLabCore(await loadCore(), COLS, ROWS);
  } catch (error) {
    renderError(host, {
      title: 'The Terrain Lab cannot start: the emss core (WebAssembly) did not load',
      error,
      hint: 'Reload the page once the core is rebuilt; the browser console has the details.',
    });
    return {};
  }
  return new TerrainLabPage(host, lab).handle();
}

class TerrainLabPage {
  private readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly status: HTMLElement;
  private readonly level: HTMLInputElement;
  private result: TerrainResult | null = null;
  private painting = false;
  private lastPainted = '';
  private frameQueued = false;
  private needsCompute = true;

  constructor(
    private readonly host: HTMLElement,
    private readonly lab: TerrainLabCore,
  ) {
    this.canvas = host.querySelector('.terrain-canvas')!;
    this.ctx = this.canvas.getContext('2d')!;
    this.status = host.querySelector('.lab-status')!;
    this.level = host.querySelector('[data-control="level"]')!;
    this.wire();
    new ResizeObserver(() => this.redraw()).observe(this.canvas.parentElement!);
    this.recompute();
  }

  handle(): PageHandle {
    return { show: () => this.redraw() };
  }

  private control<T extends HTMLElement>(name: string): T {
    return this.host.querySelector(`[data-control="${name}"]`)!;
  }

  private wire(): void {
    const c = this.canvas;
    c.style.touchAction = 'none';
    c.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      this.painting = true;
      this.lastPainted = '';
      c.setPointerCapture(e.pointerId);
      this.paintAt(e);
    });
    c.addEventListener('pointermove', (e) => {
      if (this.painting) this.paintAt(e);
    });
    const stop = (): void => {
      this.painting = false;
    };
    c.addEventListener('pointerup', stop);
    c.addEventListener('pointercancel', stop);
    c.addEventListener('contextmenu', (e) => e.preventDefault());

    this.level.addEventListener('input', () => this.recompute());
    this.control<HTMLInputElement>('max').addEventListener('change', (e) => {
      const v = Number((e.target as HTMLInputElement).value);
      this.apply(() => this.lab.setMaxHeight(v));
      this.level.max = String(Math.max(1, v));
    });
    this.control<HTMLInputElement>('dist').addEventListener('change', (e) => {
      this.apply(() => this.lab.setCutPointDistance(Number((e.target as HTMLInputElement).value)));
    });
    this.control<HTMLSelectElement>('mode').addEventListener('change', (e) => {
      this.apply(() => this.lab.setFloodMode((e.target as HTMLSelectElement).value));
    });
    this.host.querySelector('[data-action="clear"]')!.addEventListener('click', () => this.apply(() => this.lab.clear()));
    this.host.querySelector('[data-action="room"]')!.addEventListener('click', () => this.apply(() => this.exampleRoom()));
  }

  /** A walled room with a pillar, the robot's swept strip discovered: shows how the contour bends. */
  private exampleRoom(): void {
    this.lab.clear();
    for (let c = 4; c < COLS - 4; c++) {
      this.lab.setCell(c, 3, 'obstacle');
      this.lab.setCell(c, ROWS - 4, 'obstacle');
    }
    for (let r = 3; r < ROWS - 3; r++) {
      this.lab.setCell(4, r, 'obstacle');
      this.lab.setCell(COLS - 5, r, 'obstacle');
    }
    for (let c = 30; c < 34; c++) for (let r = 8; r < 12; r++) this.lab.setCell(c, r, 'obstacle');
    for (let c = 14; c < 26; c++) for (let r = ROWS / 2 - 1; r <= ROWS / 2 + 1; r++) this.lab.setCell(c, r, 'discovered');
  }

  private apply(f: () => void): void {
    try {
      f();
      this.recompute();
    } catch (error) {
      this.setStatus('error', errorMessage(error));
    }
  }

  private geometry(): { cell: number; ox: number; oy: number } {
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    const cell = Math.max(2, Math.floor(Math.min(w / COLS, h / ROWS)));
    return { cell, ox: Math.floor((w - cell * COLS) / 2), oy: Math.floor((h - cell * ROWS) / 2) };
  }

  /** The grid cell under a pointer event, or null outside the grid. */
  cellAt(e: MouseEvent): Cell | null {
    const rect = this.canvas.getBoundingClientRect();
    const { cell, ox, oy } = this.geometry();
    const col = Math.floor((e.clientX - rect.left - ox) / cell);
    const row = Math.floor((e.clientY - rect.top - oy) / cell);
    return col >= 0 && row >= 0 && col < COLS && row < ROWS ? [col, row] : null;
  }

  private paintAt(e: PointerEvent): void {
    const at = this.cellAt(e);
    if (!at) return;
    const key = `${at[0]},${at[1]}`;
    if (key === this.lastPainted) return;
    this.lastPainted = key;
    const tool = this.control<HTMLSelectElement>('tool').value as Tool;
    this.apply(() => (tool === 'robot' ? this.lab.setRobot(at[0], at[1]) : this.lab.setCell(at[0], at[1], tool)));
  }

  private recompute(): void {
    this.needsCompute = true;
    this.redraw();
  }

  private redraw(): void {
    if (this.frameQueued) return;
    this.frameQueued = true;
    requestAnimationFrame(() => {
      this.frameQueued = false;
      if (this.needsCompute) {
        this.needsCompute = false;
        this.compute();
      }
      this.draw();
    });
  }

  private compute(): void {
    const level = Number(this.level.value);
    this.host.querySelector('[data-readout="level"]')!.textContent = String(level);
    try {
      this.result = this.lab.compute(level);
      const r = this.result;
      this.setStatus('ok', r.explored ? 'Everything reachable is known: exploration would stop.' : `Peak ${r.max_height} at (${r.peak?.join(', ') ?? '–'}).`);
      this.readout('peak', String(r.max_height));
      this.readout('cuts', String(r.cut_points.length));
      this.readout('path', String(r.path.length));
      this.readout('task-level', r.task_level === null ? 'none' : String(r.task_level));
      this.host.dataset.maxHeight = String(r.max_height);
      this.host.dataset.cutPoints = String(r.cut_points.length);
    } catch (error) {
      this.result = null;
      this.setStatus('error', errorMessage(error));
    }
  }

  private draw(): void {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    const ctx = this.ctx;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0d1117';
    ctx.fillRect(0, 0, w, h);
    const r = this.result;
    if (!r) return;
    const { cell, ox, oy } = this.geometry();
    const at = (c: number, rr: number): [number, number] => [ox + c * cell, oy + rr * cell];
    for (let row = 0; row < r.rows; row++) {
      for (let col = 0; col < r.cols; col++) {
        const i = row * r.cols + col;
        const k = r.status[i];
        ctx.fillStyle = k === 2 ? COLOURS.obstacle : k === 1 ? COLOURS.discovered : unknownColour(r.heights[i] ?? 0, r.max_height);
        const [x, y] = at(col, row);
        ctx.fillRect(x, y, cell, cell);
      }
    }
    ctx.strokeStyle = COLOURS.grid;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let c = 0; c <= r.cols; c++) {
      ctx.moveTo(ox + c * cell + 0.5, oy);
      ctx.lineTo(ox + c * cell + 0.5, oy + r.rows * cell);
    }
    for (let rr = 0; rr <= r.rows; rr++) {
      ctx.moveTo(ox, oy + rr * cell + 0.5);
      ctx.lineTo(ox + r.cols * cell, oy + rr * cell + 0.5);
    }
    ctx.stroke();
    ctx.fillStyle = COLOURS.cut;
    for (const [c, rr] of r.cut_points) {
      const [x, y] = at(c, rr);
      ctx.fillRect(x + cell * 0.25, y + cell * 0.25, cell * 0.5, cell * 0.5);
    }
    if (r.path.length > 0) {
      ctx.strokeStyle = COLOURS.path;
      ctx.fillStyle = COLOURS.path;
      ctx.lineWidth = Math.max(2, cell / 6);
      ctx.beginPath();
      r.path.forEach(([c, rr], i) => {
        const [x, y] = at(c + 0.5, rr + 0.5);
        if (i === 0) ctx.moveTo(x, y);
        else ctx.lineTo(x, y);
      });
      ctx.stroke();
      for (const [c, rr] of r.path) {
        const [x, y] = at(c + 0.5, rr + 0.5);
        ctx.beginPath();
        ctx.arc(x, y, Math.max(2, cell / 5), 0, Math.PI * 2);
        ctx.fill();
      }
    }
    if (r.peak) {
      const [x, y] = at(r.peak[0], r.peak[1]);
      ctx.fillStyle = COLOURS.peak;
      ctx.fillRect(x, y, cell, cell);
    }
    const [rx, ry] = at(r.robot[0] + 0.5, r.robot[1] + 0.5);
    ctx.fillStyle = COLOURS.robot;
    ctx.beginPath();
    ctx.arc(rx, ry, cell * 0.4, 0, Math.PI * 2);
    ctx.fill();
  }

  private readout(name: string, text: string): void {
    this.host.querySelector(`[data-readout="${name}"]`)!.textContent = text;
  }

  private setStatus(state: 'hint' | 'ok' | 'error', text: string): void {
    this.status.dataset.state = state;
    this.status.textContent = text;
  }
}
