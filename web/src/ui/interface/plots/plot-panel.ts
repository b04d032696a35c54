// The Plots panel: any streamed sensor value and the Core's derived figures over time, drawn by uPlot.
// Pick the signals (a checklist with units), the window (10 s to 30 min), pause and scroll back, hover
// for the values (uPlot's cursor and legend), export the shown window as CSV. Samples go into a bounded
// ring (series-store.ts) whether the panel is visible or not; drawing happens only while it is shown,
// and only when the newest sample has moved the plot by at least a pixel.
import uPlot from 'uplot';
import type { CoreSnapshot } from '../../../core/types';
import { btn, hIn } from '../../dom';
import { plotCsv } from './plot-csv';
import { ColumnDecimator, selectWindow, WINDOWS_MS, type WindowRange } from './plot-window';
import { SERIES_CAPACITY, SeriesStore } from './series-store';
import { DEFAULT_SIGNALS, signalUnit, SignalSampler } from './signals';

const COLOURS = ['#4cc9f0', '#ffd166', '#80ed99', '#ef476f', '#c77dff', '#f8961e', '#90be6d', '#f9c74f'];
const DEFAULT_WINDOW_MS = 60_000;
const PLOT_HEIGHT_PX = 150;
const AXIS_STROKE = '#8595a3';
const GRID_STROKE = '#26323d';

function windowLabel(ms: number): string {
  return ms < 60_000 ? `${ms / 1000} s` : `${ms / 60_000} min`;
}

function fmtValue(v: number): string {
  const a = Math.abs(v);
  return a >= 1000 || Number.isInteger(v) ? v.toFixed(0) : a >= 10 ? v.toFixed(1) : v.toFixed(2);
}

export class PlotPanel {
  readonly root: HTMLElement;
  readonly store: SeriesStore;
  private readonly sampler = new SignalSampler();
  private readonly decimator = new ColumnDecimator();
  private readonly selected = new Set<string>(DEFAULT_SIGNALS);
  private readonly checklist: HTMLElement;
  private readonly checks = new Map<string, HTMLInputElement>();
  private readonly windowSel: HTMLSelectElement;
  private readonly pauseBtn: HTMLButtonElement;
  private readonly scroll: HTMLInputElement;
  private readonly status: HTMLElement;
  private readonly chartBox: HTMLElement;
  private chart: uPlot | null = null;
  private window_ms = DEFAULT_WINDOW_MS;
  /** The held window's end (Core time, ms) while paused; null = live. */
  private pausedEnd_ms: number | null = null;
  private range: WindowRange = { start_ms: -DEFAULT_WINDOW_MS, end_ms: 0, from: 0, to: 0 };
  /** Set by anything that changes what is drawn other than new samples. */
  private dirty = true;
  private drawnEnd_ms = -Infinity;
  private drawnWidth_px = 0;
  /** The chart box's width, from a ResizeObserver: reading clientWidth every frame would force a layout. */
  private boxWidth_px = 0;

  constructor(private readonly doc: Document, capacity = SERIES_CAPACITY) {
    this.store = new SeriesStore(capacity);
    this.root = hIn(doc, 'div', { class: 'panel plots', id: 'plots-panel' });
    this.windowSel = hIn(doc, 'select', { 'aria-label': 'Plot window', id: 'plot-window' });
    for (const ms of WINDOWS_MS) this.windowSel.add(new Option(windowLabel(ms), String(ms)));
    this.windowSel.value = String(DEFAULT_WINDOW_MS);
    this.windowSel.addEventListener('change', () => this.setWindow(Number(this.windowSel.value)));
    this.pauseBtn = btn('Pause', () => this.setPaused(this.pausedEnd_ms === null), { id: 'plot-pause', 'aria-pressed': 'false' }, doc);
    this.scroll = hIn(doc, 'input', { type: 'range', id: 'plot-scroll', 'aria-label': 'Scroll back (window end, s)', min: '0', max: '0', step: 'any', disabled: '' });
    this.scroll.addEventListener('input', () => {
      if (this.pausedEnd_ms === null) return;
      this.pausedEnd_ms = Number(this.scroll.value) * 1000;
      this.dirty = true;
    });
    const exportBtn = btn('Export CSV', () => this.exportCsv(), { id: 'plot-export', title: 'The shown window, every sample, one column per plotted signal' }, doc);
    this.status = hIn(doc, 'div', { class: 'plot-status', id: 'plot-status', role: 'status' });
    this.checklist = hIn(doc, 'div', { class: 'plot-signals', id: 'plot-signals', role: 'group', 'aria-label': 'Plotted signals' });
    const controls = hIn(doc, 'div', { class: 'plot-controls' },
      hIn(doc, 'div', { class: 'row' }, hIn(doc, 'label', {}, 'Window ', this.windowSel), this.pauseBtn, exportBtn),
      hIn(doc, 'div', { class: 'row' }, hIn(doc, 'label', { title: 'While paused: where the window ends' }, 'Scroll ', this.scroll)),
      this.checklist,
    );
    this.chartBox = hIn(doc, 'div', { class: 'plot-chart', id: 'plot-chart' });
    this.root.append(controls, hIn(doc, 'div', { class: 'plot-main' }, this.chartBox, this.status));
    const view = doc.defaultView;
    if (view && 'ResizeObserver' in view) {
      new view.ResizeObserver((entries) => {
        for (const e of entries) this.boxWidth_px = Math.floor(e.contentRect.width);
      }).observe(this.chartBox);
    }
  }

  /** Takes a sample from the page's latest snapshot (a new sensor frame only). */
  add(snap: CoreSnapshot): void {
    const sample = this.sampler.sample(snap);
    if (!sample) return;
    const before = this.store.length;
    this.store.push(snap.time_ms, sample);
    if (this.store.length < before) this.dirty = true; // a new Core: the ring started again
    for (const key in sample) if (!this.checks.has(key)) this.addCheck(key);
  }

  /** The signals drawn, in checklist order. */
  signals(): string[] {
    return [...this.checks.keys()].filter((k) => this.selected.has(k));
  }

  setSignal(key: string, on: boolean): void {
    if (on) this.selected.add(key);
    else this.selected.delete(key);
    const box = this.checks.get(key);
    if (box) box.checked = on;
    this.rebuild();
  }

  setWindow(window_ms: number): void {
    this.window_ms = window_ms;
    this.windowSel.value = String(window_ms);
    this.dirty = true;
  }

  setPaused(paused: boolean): void {
    this.pausedEnd_ms = paused ? this.range.end_ms : null;
    this.pauseBtn.textContent = paused ? 'Live' : 'Pause';
    this.pauseBtn.setAttribute('aria-pressed', String(paused));
    this.scroll.disabled = !paused;
    this.updateScroll();
    this.dirty = true;
  }

  /** Draws if shown and something moved; returns whether it drew (the browser benchmark counts). */
  render(visible: boolean): boolean {
    if (!visible) return false;
    if (this.boxWidth_px === 0) this.boxWidth_px = Math.floor(this.chartBox.clientWidth);
    const width = Math.max(200, this.boxWidth_px || 600);
    if (!this.chart || width !== this.drawnWidth_px) this.build(width);
    const range = selectWindow(this.store, this.window_ms, this.pausedEnd_ms);
    const px_ms = this.window_ms / width;
    if (!this.dirty && Math.abs(range.end_ms - this.drawnEnd_ms) < px_ms) return false;
    this.range = range;
    this.dirty = false;
    this.drawnEnd_ms = range.end_ms;
    this.chart!.setData(this.decimator.data(this.store, this.signals(), range, width) as uPlot.AlignedData, true);
    if (this.pausedEnd_ms === null) this.updateScroll();
    const n = range.to - range.from;
    this.status.textContent = `${n} samples in ${windowLabel(this.window_ms)}${this.pausedEnd_ms !== null ? ' (paused)' : ''} · ` +
      `${this.store.length} of ${this.store.capacity} kept (30 min at 66 Hz)`;
    return true;
  }

  /** The shown window as CSV text (every sample of the plotted signals). */
  csv(): string {
    return plotCsv(this.store, this.signals(), signalUnit, this.range);
  }

  private exportCsv(): void {
    const url = URL.createObjectURL(new Blob([this.csv()], { type: 'text/csv' }));
    const a = Object.assign(hIn(this.doc, 'a'), { href: url, download: `emss-plot-${new Date().toISOString().replace(/[:.]/g, '-')}.csv` });
    a.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }

  private updateScroll(): void {
    if (this.store.length === 0) return;
    const oldest_s = this.store.timeAt(0) / 1000;
    const newest_s = this.store.timeAt(this.store.length - 1) / 1000;
    this.scroll.min = String(Math.min(newest_s, oldest_s + this.window_ms / 1000));
    this.scroll.max = String(newest_s);
    this.scroll.value = String(this.range.end_ms / 1000);
  }

  private addCheck(key: string): void {
    const unit = signalUnit(key);
    const box = hIn(this.doc, 'input', { type: 'checkbox', 'data-signal': key });
    box.checked = this.selected.has(key);
    box.addEventListener('change', () => this.setSignal(key, box.checked));
    this.checks.set(key, box);
    this.checklist.append(hIn(this.doc, 'label', {}, box, ` ${key}`, hIn(this.doc, 'span', { class: 'plot-unit' }, unit ? ` ${unit}` : '')));
    if (this.selected.has(key)) this.rebuild();
  }

  private rebuild(): void {
    this.chart?.destroy();
    this.chart = null;
    this.dirty = true;
  }

  /** A new chart for the chosen signals: one y scale and axis per unit, so mV and ° do not share one. */
  private build(width: number): void {
    this.chart?.destroy();
    const keys = this.signals();
    const units = [...new Set(keys.map((k) => signalUnit(k) || '#'))];
    const series: uPlot.Series[] = [
      { label: 't', value: (_u, v) => (v == null ? '—' : `${v.toFixed(2)} s`) },
      ...keys.map((k, i): uPlot.Series => {
        const unit = signalUnit(k);
        return {
          label: unit ? `${k} (${unit})` : k,
          scale: unit || '#',
          stroke: COLOURS[i % COLOURS.length],
          width: 1.5,
          points: { show: false },
          value: (_u, v) => (v == null ? '—' : `${fmtValue(v)}${unit ? ' ' + unit : ''}`),
        };
      }),
    ];
    const axes: uPlot.Axis[] = [
      { stroke: AXIS_STROKE, grid: { stroke: GRID_STROKE, width: 1 }, ticks: { stroke: GRID_STROKE }, values: (_u, splits) => splits.map((s) => `${s.toFixed(0)} s`) },
      ...units.map((unit, i): uPlot.Axis => ({
        scale: unit,
        side: i % 2 === 0 ? 3 : 1,
        stroke: AXIS_STROKE,
        grid: { show: i === 0, stroke: GRID_STROKE, width: 1 },
        ticks: { stroke: GRID_STROKE },
        size: 76,
        values: (_u, splits) => splits.map((s) => `${fmtValue(s)}${unit === '#' ? '' : ' ' + unit}`),
      })),
    ];
    const scales: uPlot.Scales = { x: { time: false, range: () => [this.range.start_ms / 1000, this.range.end_ms / 1000] } };
    for (const u of units) scales[u] = { auto: true };
    this.chartBox.replaceChildren();
    this.chart = new uPlot(
      { width, height: PLOT_HEIGHT_PX, series, axes, scales, legend: { live: true }, cursor: { drag: { x: false, y: false } } },
      [[], ...keys.map(() => [])] as uPlot.AlignedData,
      this.chartBox,
    );
    this.drawnWidth_px = width;
    this.dirty = true;
  }
}
