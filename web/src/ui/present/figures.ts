// What the Present view's overlay says, as plain functions of the feed's frame, so the wording, the
// rounding and the units are unit-tested; present/page.ts only puts them into the DOM. Every number
// carries its unit; a figure the robot has not sent yet is "—", never a made-up 0.
import type { CoreSnapshot } from '../../core/types';
import type { LinkState } from '../../runtime/messages';
import type { ViewTask } from '../../runtime/view-feed';
import { chargingStateText, duration, isCharging } from '../interface/panels/battery-text';

export type Tone = 'ok' | 'warn' | 'alert' | 'muted';

export interface Figure {
  label: string;
  value: string;
  /** A second, smaller line (the charging state, the task's state). */
  detail: string;
  tone: Tone;
}

export interface PresentFigures {
  battery: Figure;
  speed: Figure;
  mode: Figure;
  task: Figure & { progress: number | null };
  coverage: Figure;
  elapsed: Figure;
}

const NONE = '—';

/** "0:42", "12:05", "1:02:09": the session's elapsed time. */
export function clock(ms: number | null): string {
  if (ms === null || !Number.isFinite(ms) || ms < 0) return NONE;
  const s = Math.floor(ms / 1000);
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const sec = String(s % 60).padStart(2, '0');
  return h > 0 ? `${h}:${String(m).padStart(2, '0')}:${sec}` : `${m}:${sec}`;
}

/** The robot's speed over the floor: the mean of the commanded wheel speeds, mm/s (as the snapshot has them). */
export function speedMmS(s: CoreSnapshot): number {
  return (s.wheels.left_mm_s + s.wheels.right_mm_s) / 2;
}

/** Packet 35 (OI mode) in words. */
export function oiModeText(mode: unknown): string | null {
  const names = ['Off', 'Passive', 'Safe', 'Full'];
  return typeof mode === 'number' && names[mode] ? names[mode]! : null;
}

/** The safety line: what holds the robot, worst first; "all clear" when nothing does. */
export function safetyText(s: CoreSnapshot): { text: string; tone: Tone } {
  const sens = s.sensors;
  if (s.emergency_stop) return { text: `E-STOP${s.emergency_stop_reason ? `: ${s.emergency_stop_reason}` : ''}`, tone: 'alert' };
  if (s.watchdog.tripped) return { text: `watchdog stop${s.watchdog.reason ? `: ${s.watchdog.reason}` : ''}`, tone: 'alert' };
  const cliff = ['cliff_left', 'cliff_front_left', 'cliff_front_right', 'cliff_right'].some((k) => sens[k] === true);
  if (cliff) return { text: 'cliff seen', tone: 'alert' };
  if (['wheel_drop_left', 'wheel_drop_right', 'wheel_drop_caster'].some((k) => sens[k] === true)) return { text: 'wheel drop', tone: 'alert' };
  if (sens.bump_left === true || sens.bump_right === true) return { text: 'bumper pressed', tone: 'warn' };
  if (s.full_mode) return { text: 'Full mode: robot safety off', tone: 'warn' };
  return { text: 'all clear', tone: 'ok' };
}

export interface FigureInput {
  link: LinkState;
  /** False when no Interface has answered for a while. */
  live: boolean;
  snapshot: CoreSnapshot | null;
  task: ViewTask | null;
  mapped_m2: number | null;
  session_ms: number | null;
}

export function presentFigures(f: FigureInput): PresentFigures {
  const s = f.live ? f.snapshot : null;
  const none = (label: string): Figure => ({ label, value: NONE, detail: '', tone: 'muted' });
  const battery = ((): Figure => {
    const b = s?.battery;
    if (!b) return none('Battery');
    const charging = isCharging(b);
    const tone: Tone = charging ? 'ok' : s!.battery_warning ? 'alert' : b.percent < 30 ? 'warn' : 'ok';
    const left = b.time_left_s !== null ? `${charging ? 'full in' : 'left'} ${duration(b.time_left_s)}` : '';
    const state = charging || b.on_home_base ? chargingStateText(b.charging_state) : '';
    return { label: 'Battery', value: `${Math.round(b.percent)} %`, detail: [state, left].filter(Boolean).join(' · '), tone };
  })();
  const speed: Figure = s ? { label: 'Speed', value: `${Math.round(Math.abs(speedMmS(s)))} mm/s`, detail: speedMmS(s) < 0 ? 'reversing' : '', tone: 'ok' } : none('Speed');
  const mode = ((): Figure => {
    if (!s) return none('Mode · safety');
    const safety = safetyText(s);
    const oi = oiModeText(s.sensors.oi_mode);
    return { label: 'Mode · safety', value: `${s.mode}${oi ? ` · ${oi}` : ''}`, detail: safety.text, tone: safety.tone };
  })();
  const task = ((): PresentFigures['task'] => {
    if (!s || !f.task) return { ...none('Task'), value: s ? 'no task' : NONE, progress: null };
    const t = f.task;
    const shown = t.state === 'Running' || t.state === 'Finished';
    const pct = Math.round(Math.min(1, Math.max(0, t.progress)) * 100);
    const detail = t.state === 'Running' ? (t.progress > 0 ? `running · ${pct} %` : 'running') : `${t.state.toLowerCase()}${t.reason ? `: ${t.reason}` : ''}`;
    return { label: 'Task', value: t.name, detail, tone: t.state === 'Failed' ? 'alert' : t.state === 'Interrupted' ? 'warn' : 'ok', progress: shown ? Math.min(1, Math.max(0, t.progress)) : null };
  })();
  const coverage: Figure =
    s && f.mapped_m2 !== null ? { label: 'Mapped', value: `${f.mapped_m2 < 10 ? f.mapped_m2.toFixed(1) : Math.round(f.mapped_m2)} m²`, detail: `${(s.distance_total_mm / 1000).toFixed(1)} m driven`, tone: 'ok' } : none('Mapped');
  const elapsed: Figure = s && f.session_ms !== null ? { label: 'Elapsed', value: clock(f.session_ms), detail: '', tone: 'ok' } : none('Elapsed');
  return { battery, speed, mode, task, coverage, elapsed };
}

/** The line under the view-only mark: what the view is showing, or why it shows nothing. */
export function statusLine(f: Pick<FigureInput, 'link' | 'live' | 'snapshot'>): string {
  if (!f.live) return 'Waiting for the emss Interface: open it in another tab of this browser and connect.';
  if (f.link === 'connected') return 'Live';
  if (f.link === 'connecting') return 'Connecting…';
  if (f.link === 'error' || f.link === 'disconnected') return 'The robot is not connected (the Interface shows why).';
  return 'The Interface is open, no robot connected.';
}
