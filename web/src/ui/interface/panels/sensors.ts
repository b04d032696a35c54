// Sensors panel: every decoded sensor packet as a live table with units (plotted over time by the
// Plots panel, ../plots/).
import { hIn } from '../../dom';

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

export class SensorsPanel {
  readonly root: HTMLElement;
  private readonly table: HTMLTableSectionElement;
  private readonly rows = new Map<string, HTMLTableCellElement>();
  private latest: Record<string, Reading> = {};

  constructor(doc: Document) {
    this.root = hIn(doc, 'div');
    this.root.className = 'panel sensors';
    const t = hIn(doc, 'table');
    t.className = 'sensor-table';
    t.createTHead().append(hIn(doc, 'tr', {}, hIn(doc, 'th', {}, 'Sensor'), hIn(doc, 'th', {}, 'Value'), hIn(doc, 'th', {}, 'Unit')));
    this.table = t.createTBody();
    this.root.append(t);
  }

  add(raw: Record<string, unknown>): void {
    this.latest = flatten(raw);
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
