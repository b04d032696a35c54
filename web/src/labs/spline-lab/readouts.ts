// Figures of the current path, formatted with their units, plus the legend of the drawing's colours.
import type { SplineLabResult } from '../../core/spline-lab';
import { PALETTE } from './palette';
import { WHEEL_LIMIT_MM_S } from './speed-plot';
import { h } from '../../ui/dom';

export interface Readouts {
  readonly element: HTMLElement;
  update(points: number, result: SplineLabResult | null, interval_ms: number, compute_ms: number | null): void;
}

const FIELDS = [
  ['waypoints', 'Way points'],
  ['path-length', 'Path length'],
  ['ticks', 'Ticks'],
  ['duration', 'Drive time'],
  ['max-speed', 'Max wheel speed'],
  ['start-heading', 'Start heading'],
  ['compute', 'Core compute'],
] as const;

export function buildReadouts(): Readouts {
  const dl = h('dl');
  dl.className = 'readouts';
  const dd = new Map<string, HTMLElement>();
  for (const [id, label] of FIELDS) {
    const t = h('dt');
    t.textContent = label;
    const d = h('dd');
    d.dataset.readout = id;
    d.textContent = '–';
    dl.append(t, d);
    dd.set(id, d);
  }
  const set = (id: string, text: string): void => {
    dd.get(id)!.textContent = text;
  };
  return {
    element: dl,
    update(points, r, interval_ms, compute_ms) {
      set('waypoints', String(points));
      set('path-length', r ? `${fmt(r.path_length_mm, 0)} mm` : '–');
      set('ticks', r ? String(r.ticks) : '–');
      set('duration', r ? `${fmt((r.ticks * interval_ms) / 1000, 1)} s` : '–');
      set('max-speed', r ? `${fmt(r.max_wheel_speed_mm_s, 1)} mm/s` : '–');
      dd.get('max-speed')!.classList.toggle('at-limit', !!r && r.max_wheel_speed_mm_s >= WHEEL_LIMIT_MM_S - 0.5);
      set('start-heading', r && r.start_heading_deg !== null ? `${fmt(r.start_heading_deg, 1)}°` : '–');
      set('compute', compute_ms === null ? '–' : `${fmt(compute_ms, 2)} ms`);
    },
  };
}

export function buildLegend(): HTMLElement {
  const ul = h('ul');
  ul.className = 'legend';
  const items: [string, string, string][] = [
    [PALETTE.curve, 'line', 'Navigation curve'],
    [PALETTE.left, 'line', 'Left wheel curve · nodes'],
    [PALETTE.right, 'line', 'Right wheel curve · nodes'],
    [PALETTE.limit, 'dash', '±500 mm/s wheel limit'],
    [PALETTE.robot, 'ring', 'Create footprint (Ø 330 mm)'],
  ];
  for (const [colour, kind, text] of items) {
    const li = h('li');
    const sw = h('span');
    sw.className = `swatch ${kind}`;
    sw.style.setProperty('--c', colour);
    li.append(sw, text);
    ul.append(li);
  }
  return ul;
}

function fmt(v: number, digits: number): string {
  return v.toLocaleString('en-US', { minimumFractionDigits: digits, maximumFractionDigits: digits });
}
