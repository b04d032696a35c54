// What the battery gauge says, as plain functions of the Core's snapshot (BatteryView) and the running
// mission's figures, so the wording and the numbers are unit-tested; panels/battery.ts only puts them
// into the DOM. Every number carries its unit.
import type { BatteryView, Pose, TaskInfo } from '../../../core/types';

/** The Create's pack (packet 26) and so the range of the emulator's starting charge, mAh. */
export const PACK_CAPACITY_MAH = 3000;

export type Level = 'ok' | 'low' | 'critical' | 'charging';

/** The bar's colour class: charging, or by charge against the `battery.warn_percent` setting (and half of it). */
export function levelOf(b: BatteryView, warnPercent: number): Level {
  if (isCharging(b)) return 'charging';
  if (b.percent < warnPercent / 2) return 'critical';
  if (b.percent < warnPercent) return 'low';
  return 'ok';
}

/** As the engine's `BatteryView::charging`: a charging state of the charger, or current flowing in. */
export function isCharging(b: BatteryView): boolean {
  return ['Reconditioning', 'Full', 'Trickle', 'Waiting'].includes(b.charging_state) || b.current_ma > 0;
}

/** Packet 21 in words. */
export function chargingStateText(state: string): string {
  const words: Record<string, string> = {
    NotCharging: 'not charging',
    Reconditioning: 'reconditioning charge',
    Full: 'charging (fast)',
    Trickle: 'trickle charging (full)',
    Waiting: 'waiting to charge',
    Fault: 'charging fault',
  };
  return words[state] ?? `charging state ${state}`;
}

/** "1 h 05 min", "12 min", "40 s"; "—" for nothing. */
export function duration(s: number | null | undefined): string {
  if (s === null || s === undefined || !Number.isFinite(s) || s < 0) return '—';
  if (s < 60) return `${Math.round(s)} s`;
  const min = Math.round(s / 60);
  if (min < 60) return `${min} min`;
  return `${Math.floor(min / 60)} h ${String(min % 60).padStart(2, '0')} min`;
}

export interface GaugeLines {
  percent: string;
  charge: string;
  electrical: string;
  state: string;
  time: string;
  consumption: string;
}

/**
 * `temperatureStreamed`: whether the robot sends packet 24 at all (the snapshot's `sensors` has only
 * what arrived); without it the view's 0 °C is no reading, and the gauge says so instead.
 */
export function gaugeLines(b: BatteryView, temperatureStreamed = true): GaugeLines {
  const charging = isCharging(b);
  const ma = Math.round(b.current_ma);
  const flow = ma > 0 ? 'charging' : ma < 0 ? 'discharging' : 'no current';
  const where = b.on_home_base ? ' · on the Home Base' : b.internal_charger ? ' · charger plugged in' : '';
  return {
    percent: `${b.percent.toFixed(1)} %`,
    charge: `${Math.round(b.charge_mah)} of ${Math.round(b.capacity_mah)} mAh`,
    electrical: `${(b.voltage_mv / 1000).toFixed(2)} V · ${ma > 0 ? '+' : ''}${ma} mA (${flow}) · ${temperatureStreamed ? `${b.temperature_c.toFixed(0)} °C` : '— °C (not streamed)'}`,
    state: `${capitalise(chargingStateText(b.charging_state))}${where}`,
    time: charging
      ? `Full in ${duration(b.time_left_s)}`
      : b.time_left_s === null
        ? 'Time left: — (no draw measured)'
        : `Time left at this draw: ${duration(b.time_left_s)}`,
    consumption: `Driving costs ${b.mah_per_m.toFixed(2)} mAh/m (${b.consumption_measured ? 'measured on this robot' : 'assumed: battery.default_consumption_mah_per_m'})`,
  };
}

/** The running (or else the latest) mission task's state, from its figures; null without one. */
export function missionLine(tasks: readonly TaskInfo[]): string | null {
  const missions = tasks.filter((t) => t.name === 'mission');
  const m = missions.find((t) => t.state === 'Running') ?? missions[missions.length - 1];
  if (!m) return null;
  const f = m.figures;
  const phase = typeof f.phase === 'string' ? f.phase : m.state.toLowerCase();
  const cycles = typeof f.cycles === 'number' ? f.cycles : 0;
  const parts = [`Mission (task ${m.id}): ${phase}`, `${cycles} charge cycle${cycles === 1 ? '' : 's'}`];
  if (typeof f.pass === 'number' && typeof f.passes === 'number') parts.push(`pass ${f.pass} of ${f.passes === 0 ? 'until stopped' : f.passes}`);
  if (typeof f.docks === 'number') parts.push(`${f.docks} dock${f.docks === 1 ? '' : 's'}`);
  // Only while it explores: at home the estimate of the last trip out means nothing.
  if (phase === 'exploring' && m.state === 'Running') {
    parts.push(typeof f.next_return_s === 'number' ? `next return in about ${duration(f.next_return_s)}` : 'next return: not estimated yet');
  }
  if (typeof f.explore_task === 'string' && f.explore_task) parts.push(`exploring with ${f.explore_task}`);
  if (typeof f.reason === 'string' && f.reason) parts.push(f.reason);
  return parts.join(' · ');
}

/** The dock task's state, from its figures; null without one. */
export function dockLine(tasks: readonly TaskInfo[]): string | null {
  const docks = tasks.filter((t) => t.name === 'dock');
  const d = docks.find((t) => t.state === 'Running') ?? docks[docks.length - 1];
  if (!d) return null;
  const f = d.figures;
  const phase = typeof f.phase === 'string' ? f.phase : d.state.toLowerCase();
  const parts = [`Dock (task ${d.id}): ${phase}`];
  if (typeof f.attempts === 'number') parts.push(`attempt ${f.attempts}`);
  if (f.docked === true && phase !== 'docked') parts.push('docked');
  if (typeof f.reason === 'string' && f.reason) parts.push(f.reason);
  else if (d.state === 'Failed' || d.state === 'Interrupted') parts.push(d.reason);
  return parts.join(' · ');
}

/** What the robot knows of its base (the snapshot's `home_base`, the robot's frame). */
export function knownBaseLine(base: Pose | null): string {
  if (!base) return 'No Home Base known: place one with the viewport tool “Place Home Base”, set home_base.pose, or start the robot on its base.';
  return `Home Base known at x ${Math.round(base.x_mm)} mm, y ${Math.round(base.y_mm)} mm, beams at ${Math.round(base.heading_deg)}°`;
}

/**
 * The emulator's starting charge from the page's field: `text` in mAh or % of the 3000 mAh pack; the
 * answer in mAh. Throws naming the value and the allowed range.
 */
export function startingChargeMah(text: string, unit: 'mAh' | '%'): number {
  const v = Number(text.trim());
  if (text.trim() === '' || !Number.isFinite(v)) throw new Error(`The emulator's starting charge "${text}" is not a number; enter 0–${PACK_CAPACITY_MAH} mAh or 0–100 %.`);
  if (unit === '%') {
    if (v < 0 || v > 100) throw new Error(`The emulator's starting charge ${v} % is outside 0–100 %.`);
    return (v / 100) * PACK_CAPACITY_MAH;
  }
  if (v < 0 || v > PACK_CAPACITY_MAH) throw new Error(`The emulator's starting charge ${v} mAh is outside 0–${PACK_CAPACITY_MAH} mAh (the Create's pack).`);
  return v;
}

function capitalise(s: string): string {
  return s.charAt(0).toUpperCase() + s.slice(1);
}
