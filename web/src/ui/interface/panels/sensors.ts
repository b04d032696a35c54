// Sensors panel: every decoded sensor packet as a live table with units, and plots over the last minute
// for distance/angle, IR range and the battery.
import { hIn } from '../../dom';

const WINDOW_MS = 60_000;

export type Reading = number | boolean | string;

/** Units from the core's field-name suffixes (the project's naming rule), or known packet names. */
export function unitOf(key: string): string {
  const suffixes: [RegExp, string][] = [
    [/_mm_s$/, 'mm/s'],
    [/_deg_s$/, '°/s'],
    [/_mm$/, 'mm'],
    [/_deg$/, '°'],
    [/_mv$/i, 'mV'],
    [/_ma$/i, 'mA'],
    [/_mah$/i, 'mAh'],
    [/_c$/i, '°C'],
    [/_ms$/, 'ms'],
    [/_s$/, 's'],
  ];
  for (const [re, u] of suffixes) if (re.test(key)) return u;
  return '';
}

export const PLOTS: { title: string; match: RegExp }[] = [
  { title: 'Distance', match: /^distance/ },
  { title: 'Angle', match: /^angle/ },
  { title: 'IR range', match: /ir_range|range_mm|cargo_bay_analog|analog/ },
  { title: 'Battery voltage', match: /voltage/ },
  { title: 'Battery current', match: /current/ },
  { title: 'Battery charge', match: /charge(?!r|_state|ing)/ },
];

export class SensorsPanel {
  readonly root: HTMLElement;
  private readonly table: HTMLTableSectionElement;
  private readonly rows = new Map<string, HTMLTableCellElement>();
  private readonly series = new Map<string, [number, number][]>();
  private readonly plots: { title: string; match: RegExp; canvas: HTMLCanvasElement; key: string | null }[];
  private latest: Record<string, Reading> = {};

  constructor(doc: Document) {
    this.root = hIn(doc, 'div');
    this.root.className = 'panel sensors';
    const t = hIn(doc, 'table');
    t.className = 'sensor-table';
    t.createTHead().append(hIn(doc, 'tr', {}, hIn(doc, 'th', {}, 'Sensor'), hIn(doc, 'th', {}, 'Value'), hIn(doc, 'th', {}, 'Unit')));
    this.table = t.createTBody();
    const plotBox = hIn(doc, 'div');
    plotBox.className = 'sensor-plots';
    this.plots = PLOTS.map((p) => {
      const canvas = hIn(doc, 'canvas');
      canvas.width = 260;
      canvas.height = 70;
      canvas.title = p.title;
      plotBox.append(canvas);
      return { ...p, canvas, key: null };
    });
    this.root.append(t, plotBox);
  }

  add(raw: Record<string, unknown>, nowMs: number): void {
    const sensors = flatten(raw);
    this.latest = sensors;
    for (const [k, v] of Object.entries(sensors)) {
      if (typeof v !== 'number') continue;
      let s = this.series.get(k);
      if (!s) this.series.set(k, (s = []));
      s.push([nowMs, v]);
      while (s.length && nowMs - s[0]![0] > WINDOW_MS) s.shift();
    }
  }

  render(visible: boolean): void {
    if (!visible) return;
    for (const [k, v] of Object.entries(this.latest)) {
      let cell = this.rows.get(k);
      if (!cell) {
        const tr = this.table.insertRow();
        tr.insertCell().textContent = k;
        cell = tr.insertCell();
        tr.insertCell().textContent = unitOf(k);
        this.rows.set(k, cell);
      }
      cell.textContent = typeof v === 'number' ? (Number.isInteger(v) ? String(v) : v.toFixed(2)) : typeof v === 'string' ? v : v ? 'yes' : 'no';
    }
    for (const p of this.plots) {
      p.key ??= [...this.series.keys()].find((k) => p.match.test(k)) ?? null;
      plot(p.canvas, `${p.title}${p.key ? ` (${p.key}${unitOf(p.key) ? ', ' + unitOf(p.key) : ''})` : ' — no data'}`, p.key ? this.series.get(p.key)! : []);
    }
  }
}

/** Nested packets (`{ bumps: { left, right } }`) become `bumps.left`, `bumps.right`; arrays and nulls drop. */
export function flatten(v: Record<string, unknown>, prefix = '', out: Record<string, Reading> = {}): Record<string, Reading> {
  for (const [k, x] of Object.entries(v)) {
    const key = prefix ? `${prefix}.${k}` : k;
    if (typeof x === 'number' || typeof x === 'boolean' || typeof x === 'string') out[key] = x;
    else if (x && typeof x === 'object' && !Array.isArray(x)) flatten(x as Record<string, unknown>, key, out);
  }
  return out;
}

function plot(canvas: HTMLCanvasElement, title: string, pts: [number, number][]): void {
  const ctx = canvas.getContext('2d')!;
  const { width: w, height: h } = canvas;
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = '#0b1015';
  ctx.fillRect(0, 0, w, h);
  ctx.fillStyle = '#8595a3';
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillText(title, 4, 12);
  if (pts.length < 2) return;
  const t1 = pts[pts.length - 1]![0];
  let lo = Infinity;
  let hi = -Infinity;
  for (const [, v] of pts) {
    lo = Math.min(lo, v);
    hi = Math.max(hi, v);
  }
  if (hi === lo) {
    hi += 1;
    lo -= 1;
  }
  ctx.fillText(`${+hi.toPrecision(4)}`, w - 50, 12);
  ctx.fillText(`${+lo.toPrecision(4)}`, w - 50, h - 3);
  ctx.beginPath();
  pts.forEach(([t, v], i) => {
    const x = w - ((t1 - t) / WINDOW_MS) * w;
    const y = h - 4 - ((v - lo) / (hi - lo)) * (h - 20);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  ctx.strokeStyle = 'rgb(76, 201, 240)';
  ctx.lineWidth = 1.5;
  ctx.stroke();
}
