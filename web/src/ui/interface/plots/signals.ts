// What can be plotted, from each new snapshot: every numeric or on/off field of the streamed sensor
// frame (as the Sensors table names them), and the Core's derived figures — the tracked forward speed,
// heading and position, the IR range and the battery's charge in percent.
import type { CoreSnapshot } from '../../../core/types';
import { flatten, unitOf } from '../panels/sensors';

export const TRACKED_SPEED = 'tracked.speed_mm_s';
export const TRACKED_HEADING = 'tracked.heading_deg';
export const BATTERY_PERCENT = 'battery.percent';

/** The signals ticked when the plot first opens. */
export const DEFAULT_SIGNALS = [TRACKED_SPEED, TRACKED_HEADING, BATTERY_PERCENT] as const;

/** The tracked speed is measured over this much of the Core's time, so one frame's jitter is smoothed. */
export const SPEED_SPAN_MS = 200;

export function signalUnit(key: string): string {
  if (/percent$/.test(key)) return '%';
  return unitOf(key);
}

interface PoseAt {
  time_ms: number;
  x_mm: number;
  y_mm: number;
}

/**
 * Turns the snapshots the page pulls (one per displayed frame) into samples: a snapshot whose sensor
 * frame count has not moved adds nothing, so at most one sample per sensor frame is kept. Nor does
 * one whose Core time is within a millisecond of the last sample's (frames that arrived bunched on a
 * loaded machine, parsed before the Core's clock moved): a time series has one value per time, and
 * the CSV export's times are to the millisecond.
 */
export class SignalSampler {
  private lastFrames = -1;
  private lastTime_ms = -Infinity;
  private poses: PoseAt[] = [];

  /** The sample of a snapshot with a new sensor frame, or null. */
  sample(snap: CoreSnapshot): Record<string, number> | null {
    // frames 0: the Core has no sensor frame yet, so nothing of the robot to plot.
    if (snap.frames === this.lastFrames || snap.frames === 0) return null;
    if (snap.frames < this.lastFrames || snap.time_ms < this.lastTime_ms) {
      this.poses = []; // a new Core
      this.lastTime_ms = -Infinity;
    }
    this.lastFrames = snap.frames;
    if (snap.time_ms < this.lastTime_ms + 1) return null;
    this.lastTime_ms = snap.time_ms;
    const out: Record<string, number> = {};
    for (const [k, v] of Object.entries(flatten(snap.sensors ?? {}))) {
      if (typeof v === 'number') out[k] = v;
      else if (typeof v === 'boolean') out[k] = v ? 1 : 0;
    }
    const p = snap.pose;
    out[TRACKED_HEADING] = p.heading_deg;
    out['tracked.x_mm'] = p.x_mm;
    out['tracked.y_mm'] = p.y_mm;
    const speed = this.speed({ time_ms: snap.time_ms, x_mm: p.x_mm, y_mm: p.y_mm }, p.heading_deg);
    if (speed !== null) out[TRACKED_SPEED] = speed;
    if (snap.ir_range_mm !== null) out['ir_range_mm'] = snap.ir_range_mm;
    if (snap.battery) out[BATTERY_PERCENT] = snap.battery.percent;
    return out;
  }

  /** Forward speed (negative backing up) over the last SPEED_SPAN_MS of tracked poses. */
  private speed(now: PoseAt, heading_deg: number): number | null {
    const poses = this.poses;
    if (poses.length && now.time_ms < poses[poses.length - 1]!.time_ms) poses.length = 0;
    poses.push(now);
    while (poses.length > 2 && now.time_ms - poses[1]!.time_ms >= SPEED_SPAN_MS) poses.shift();
    const then = poses[0]!;
    const dt_ms = now.time_ms - then.time_ms;
    if (dt_ms <= 0) return null;
    // Heading θ faces (cos θ, −sin θ) in the floor frame (y down).
    const th = (heading_deg * Math.PI) / 180;
    const forward_mm = (now.x_mm - then.x_mm) * Math.cos(th) - (now.y_mm - then.y_mm) * Math.sin(th);
    return (forward_mm / dt_ms) * 1000;
  }
}
