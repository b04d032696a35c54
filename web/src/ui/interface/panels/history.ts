// History (report 5.4.1): the core's log plus the page's own connection events, time-stamped, filtered
// by level, downloadable as a text file.
import type { LogEntry } from '../../../core/types';
import { hIn } from '../../dom';

export const LEVELS: LogEntry['level'][] = ['info', 'warning', 'error', 'collision', 'mode'];
const MAX_ENTRIES = 5000;

/** Wall-clock time of day when known (page and core entries then sort together), else the core's seconds. */
export function formatEntry(e: LogEntry): string {
  const from = e.source ? `[${e.source}] ` : '';
  const when = e.wall_ms ? timeOfDay(e.wall_ms) : `${(e.time_ms / 1000).toFixed(3).padStart(9)} s`;
  return `${when}  ${e.level.toUpperCase().padEnd(9)} ${from}${e.message}`;
}

function timeOfDay(ms: number): string {
  const d = new Date(ms);
  const p = (n: number, w = 2): string => String(n).padStart(w, '0');
  return `${p(d.getHours())}:${p(d.getMinutes())}:${p(d.getSeconds())}.${p(d.getMilliseconds(), 3)}`;
}

export class HistoryPanel {
  readonly root: HTMLElement;
  readonly entries: LogEntry[] = [];
  private readonly list: HTMLElement;
  private readonly filter: HTMLSelectElement;
  private dirty = true;

  constructor(private readonly doc: Document) {
    this.root = hIn(doc, 'div');
    this.root.className = 'panel history';
    const bar = hIn(doc, 'div');
    bar.className = 'panel-bar';
    this.filter = hIn(doc, 'select');
    this.filter.setAttribute('aria-label', 'History level filter');
    for (const v of ['all', ...LEVELS]) this.filter.add(new Option(v === 'all' ? 'All levels' : v, v));
    this.filter.addEventListener('change', () => (this.dirty = true));
    const dl = hIn(doc, 'button');
    dl.type = 'button';
    dl.textContent = 'Download';
    dl.addEventListener('click', () => this.download());
    const clear = hIn(doc, 'button');
    clear.type = 'button';
    clear.textContent = 'Clear';
    clear.addEventListener('click', () => {
      this.entries.length = 0;
      this.dirty = true;
    });
    bar.append('Level ', this.filter, dl, clear);
    this.list = hIn(doc, 'pre');
    this.list.className = 'history-list';
    this.root.append(bar, this.list);
  }

  add(entries: LogEntry[]): void {
    if (!entries.length) return;
    this.entries.push(...entries);
    if (this.entries.length > MAX_ENTRIES) this.entries.splice(0, this.entries.length - MAX_ENTRIES);
    this.dirty = true;
  }

  render(): void {
    if (!this.dirty) return;
    this.dirty = false;
    const level = this.filter.value;
    const shown = this.entries.filter((e) => level === 'all' || e.level === level).slice(-300);
    this.list.replaceChildren(
      ...shown.map((e) => {
        const line = hIn(this.doc, 'div');
        line.className = `log-${e.level}`;
        line.textContent = formatEntry(e);
        return line;
      }),
    );
    this.list.scrollTop = this.list.scrollHeight;
  }

  text(): string {
    return this.entries.map(formatEntry).join('\n') + '\n';
  }

  private download(): void {
    const url = URL.createObjectURL(new Blob([this.text()], { type: 'text/plain' }));
    const a = hIn(this.doc, 'a');
    a.href = url;
    a.download = `emss-history-${new Date().toISOString().replace(/[:.]/g, '-')}.txt`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }
}
