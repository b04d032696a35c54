// The battery gauge (issue 11): the charge as a bar coloured by level and in %, mAh, V, mA, °C, the
// charging state in words, the time left at the present draw (or to full while charging), what driving
// costs per metre; the Core's low-battery warning; the mission's phase, charge cycles and next return;
// where the robot believes its Home Base is; and "Dock now". The words come from battery-text.ts.
import type { CoreSnapshot, TaskInfo } from '../../../core/types';
import { hIn } from '../../dom';
import { dockLine, gaugeLines, knownBaseLine, levelOf, missionLine } from './battery-text';

export interface BatteryPanelDeps {
  /** The `battery.warn_percent` setting (the bar turns amber below it, red below half of it). */
  warnPercent(): number;
  /** The Core's dock_now; rejects with the Core's message (e.g. no base known). */
  dockNow(): Promise<unknown>;
  connected(): boolean;
  log(level: 'info' | 'warning' | 'error', message: string): void;
}

export class BatteryPanel {
  readonly root: HTMLElement;
  /** The low-battery warning again, for the page to show where it is seen first (beside the E-STOP). */
  readonly banner: HTMLElement;
  private readonly progress: HTMLProgressElement;
  private readonly percent: HTMLElement;
  private readonly lines: Record<'charge' | 'electrical' | 'state' | 'time' | 'consumption', HTMLElement>;
  private readonly warning: HTMLElement;
  private readonly mission: HTMLElement;
  private readonly dock: HTMLElement;
  private readonly base: HTMLElement;
  private readonly dockBtn: HTMLButtonElement;
  private readonly dockStatus: HTMLElement;
  private readonly empty: HTMLElement;
  private lastWarning: string | null = null;

  constructor(doc: Document, private readonly deps: BatteryPanelDeps) {
    const line = (id: string): HTMLElement => hIn(doc, 'div', { class: 'battery-line', id });
    this.progress = hIn(doc, 'progress', { id: 'battery-bar', max: '100', value: '0', 'aria-label': 'Battery charge, %' });
    this.percent = hIn(doc, 'strong', { id: 'battery-percent' }, '— %');
    this.lines = {
      charge: line('battery-charge'),
      electrical: line('battery-electrical'),
      state: line('battery-state'),
      time: line('battery-time'),
      consumption: line('battery-consumption'),
    };
    this.warning = hIn(doc, 'div', { class: 'battery-warning', id: 'battery-warning', role: 'alert', hidden: '' });
    this.banner = hIn(doc, 'div', { class: 'battery-banner', id: 'battery-banner', role: 'alert', hidden: '' });
    this.mission = line('mission-status');
    this.dock = line('dock-status');
    this.base = line('home-base-known');
    this.empty = hIn(doc, 'div', { class: 'battery-line muted', id: 'battery-empty' }, 'No battery readings yet: connect to the robot.');
    this.dockBtn = hIn(doc, 'button', { type: 'button', id: 'dock-now', title: 'Send the robot to its Home Base now (a running mission turns home)' }, 'Dock now');
    this.dockBtn.addEventListener('click', () => void this.onDockNow());
    this.dockStatus = hIn(doc, 'div', { class: 'battery-line', id: 'dock-now-status', role: 'status' });
    this.root = hIn(doc, 'fieldset', { class: 'battery', id: 'battery-panel' },
      hIn(doc, 'legend', {}, 'Battery & Home Base'),
      hIn(doc, 'div', { class: 'battery-head' }, this.progress, this.percent),
      this.empty,
      this.lines.charge, this.lines.electrical, this.lines.state, this.lines.time, this.lines.consumption,
      this.warning,
      this.mission, this.dock, this.base,
      hIn(doc, 'div', { class: 'row' }, this.dockBtn),
      this.dockStatus,
    );
  }

  render(snap: CoreSnapshot | null, tasks: readonly TaskInfo[]): void {
    const b = snap?.battery ?? null;
    this.empty.hidden = !!b;
    for (const el of Object.values(this.lines)) el.hidden = !b;
    if (b) {
      const text = gaugeLines(b, 'battery_temperature_c' in (snap?.sensors ?? {}));
      set(this.percent, text.percent);
      for (const k of Object.keys(this.lines) as (keyof typeof this.lines)[]) set(this.lines[k], text[k]);
      const v = Math.max(0, Math.min(100, b.percent));
      if (Math.abs(this.progress.value - v) > 0.05) this.progress.value = v;
      const level = levelOf(b, this.deps.warnPercent());
      if (this.progress.dataset.level !== level) this.progress.dataset.level = level;
    } else {
      set(this.percent, '— %');
      this.progress.value = 0;
      delete this.progress.dataset.level;
    }
    const warning = snap?.battery_warning ?? null;
    for (const el of [this.warning, this.banner]) {
      set(el, warning ?? '');
      el.hidden = !warning;
    }
    // Into the History once as it comes up (the sentence itself changes with the charge).
    if (warning && !this.lastWarning) this.deps.log('warning', warning);
    this.lastWarning = warning;
    const mission = missionLine(tasks);
    set(this.mission, mission ?? '');
    this.mission.hidden = !mission;
    const dock = dockLine(tasks);
    set(this.dock, dock ?? '');
    this.dock.hidden = !dock;
    set(this.base, snap ? knownBaseLine(snap.home_base) : '');
    this.base.hidden = !snap;
    this.dockBtn.disabled = !this.deps.connected();
  }

  private async onDockNow(): Promise<void> {
    this.dockStatus.dataset.error = 'false';
    set(this.dockStatus, 'Sending the robot home…');
    try {
      await this.deps.dockNow();
      set(this.dockStatus, 'Dock now sent: the robot is going to its Home Base (the Dock or Mission line above shows how it goes).');
      this.deps.log('info', 'Dock now: the robot is going to its Home Base.');
    } catch (e) {
      const text = `Dock now was refused: ${e instanceof Error ? e.message : String(e)}`;
      this.dockStatus.dataset.error = 'true';
      set(this.dockStatus, text);
      this.deps.log('error', text);
    }
  }
}

/** Writes text only when it changed (the panel renders every frame). */
function set(el: HTMLElement, text: string): void {
  if (el.textContent !== text) el.textContent = text;
}
