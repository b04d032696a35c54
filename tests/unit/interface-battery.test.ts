// The battery gauge's words and numbers (panels/battery-text.ts) and the Home Base math the viewport
// draws and the Place Home Base tool uses (viewport/home-base.ts), in the y-down, counter-clockwise frame.
import { describe, expect, it } from 'vitest';
import type { BatteryView, TaskInfo } from '../../web/src/core/types';
import {
  chargingStateText,
  dockLine,
  duration,
  gaugeLines,
  isCharging,
  knownBaseLine,
  levelOf,
  missionLine,
  startingChargeMah,
} from '../../web/src/ui/interface/panels/battery-text';
import { buoySectors, dockedPose, forward, headingTowards, placedBase, poseText } from '../../web/src/ui/interface/viewport/home-base';

function battery(over: Partial<BatteryView> = {}): BatteryView {
  return {
    percent: 62.34,
    charge_mah: 1870.2,
    capacity_mah: 3000,
    voltage_mv: 15_210,
    current_ma: -1002,
    temperature_c: 24.4,
    charging_state: 'NotCharging',
    on_home_base: false,
    internal_charger: false,
    time_left_s: 6720,
    mah_per_m: 1.3889,
    consumption_measured: true,
    ...over,
  };
}

function task(id: number, name: string, state: 'Running' | 'Waiting' | 'Finished', figures: Record<string, unknown>): TaskInfo {
  return { id, name, progress: 0, figures, state } as TaskInfo;
}

describe('battery gauge text', () => {
  it('shows every figure with its unit and the current’s sign in words', () => {
    const l = gaugeLines(battery());
    expect(l.percent).toBe('62.3 %');
    expect(l.charge).toBe('1870 of 3000 mAh');
    expect(l.electrical).toBe('15.21 V · -1002 mA (discharging) · 24 °C');
    expect(l.state).toBe('Not charging');
    expect(l.time).toBe('Time left at this draw: 1 h 52 min');
    expect(l.consumption).toBe('Driving costs 1.39 mAh/m (measured on this robot)');
  });

  it('while charging on the base: + current, time to full, the charger state in words', () => {
    const l = gaugeLines(battery({ current_ma: 1480, charging_state: 'Full', on_home_base: true, time_left_s: 2700, consumption_measured: false }));
    expect(l.electrical).toContain('+1480 mA (charging)');
    expect(l.state).toBe('Charging (fast) · on the Home Base');
    expect(l.time).toBe('Full in 45 min');
    expect(l.consumption).toContain('assumed: battery.default_consumption_mah_per_m');
  });

  it('a temperature the robot does not stream is not shown as 0 °C', () => {
    expect(gaugeLines(battery({ temperature_c: 0 }), false).electrical).toBe('15.21 V · -1002 mA (discharging) · — °C (not streamed)');
  });

  it('no draw: no time left rather than infinity', () => {
    expect(gaugeLines(battery({ current_ma: 0, time_left_s: null })).time).toBe('Time left: — (no draw measured)');
  });

  it('the bar is coloured by level against battery.warn_percent, charging first', () => {
    expect(levelOf(battery({ percent: 80 }), 20)).toBe('ok');
    expect(levelOf(battery({ percent: 15 }), 20)).toBe('low');
    expect(levelOf(battery({ percent: 9 }), 20)).toBe('critical');
    expect(levelOf(battery({ percent: 9, charging_state: 'Full', current_ma: 1500 }), 20)).toBe('charging');
    expect(isCharging(battery({ charging_state: 'Trickle', current_ma: -10 }))).toBe(true);
    expect(isCharging(battery())).toBe(false);
  });

  it('durations and charging states read as words', () => {
    expect(duration(40)).toBe('40 s');
    expect(duration(125)).toBe('2 min');
    expect(duration(3900)).toBe('1 h 05 min');
    expect(duration(null)).toBe('—');
    expect(duration(Number.POSITIVE_INFINITY)).toBe('—');
    expect(chargingStateText('Waiting')).toBe('waiting to charge');
    expect(chargingStateText('Fault')).toBe('charging fault');
  });

  it('the mission line: phase, cycles, docks and next return from the running mission', () => {
    const rows = [
      task(1, 'mission', 'Finished', { phase: 'done', cycles: 4 }),
      task(2, 'mission', 'Running', { phase: 'exploring', cycles: 1, pass: 2, passes: 3, docks: 1, dock_attempts: 2, next_return_s: 840, explore_task: 'spline-discovery', reason: null }),
    ];
    expect(missionLine(rows)).toBe('Mission (task 2): exploring · 1 charge cycle · pass 2 of 3 · 1 dock · next return in about 14 min · exploring with spline-discovery');
    expect(missionLine([task(3, 'mission', 'Running', { phase: 'charging', cycles: 2, next_return_s: 0 })])).toBe('Mission (task 3): charging · 2 charge cycles');
    expect(missionLine([task(3, 'mission', 'Running', { phase: 'exploring', cycles: 0, next_return_s: null })])).toBe('Mission (task 3): exploring · 0 charge cycles · next return: not estimated yet');
    expect(missionLine([task(4, 'straight-path', 'Running', {})])).toBeNull();
  });

  it('the dock line: phase, attempts, docked', () => {
    expect(dockLine([task(5, 'dock', 'Running', { phase: 'approach', attempts: 2, docked: false, reason: '' })])).toBe('Dock (task 5): approach · attempt 2');
    expect(dockLine([task(5, 'dock', 'Finished', { phase: 'done', attempts: 1, docked: true })])).toBe('Dock (task 5): done · attempt 1 · docked');
    expect(dockLine([task(5, 'dock', 'Finished', { phase: 'docked', attempts: 1, docked: true, reason: null })])).toBe('Dock (task 5): docked · attempt 1');
    expect(dockLine([])).toBeNull();
  });

  it('the known base, or how to give the robot one', () => {
    expect(knownBaseLine({ x_mm: 2425.4, y_mm: 125, heading_deg: -90 })).toBe('Home Base known at x 2425 mm, y 125 mm, beams at -90°');
    expect(knownBaseLine(null)).toContain('Place Home Base');
  });

  it('the emulator’s starting charge: mAh or % of 3000 mAh, out of range named with the range', () => {
    expect(startingChargeMah('450', 'mAh')).toBe(450);
    expect(startingChargeMah('10', '%')).toBe(300);
    expect(startingChargeMah('0', 'mAh')).toBe(0);
    expect(() => startingChargeMah('3500', 'mAh')).toThrow(/3500 mAh is outside 0–3000 mAh/);
    expect(() => startingChargeMah('120', '%')).toThrow(/120 % is outside 0–100 %/);
    expect(() => startingChargeMah('lots', 'mAh')).toThrow(/"lots" is not a number/);
    expect(() => startingChargeMah('', 'mAh')).toThrow(/not a number/);
  });
});

describe('Home Base geometry', () => {
  it('headings face (cos θ, −sin θ): 90° is up the screen', () => {
    const [x, y] = forward(90);
    expect(x).toBeCloseTo(0, 12);
    expect(y).toBeCloseTo(-1, 12);
    expect(headingTowards([0, 0], [0, -10])).toBeCloseTo(90, 12);
    expect(headingTowards([0, 0], [-10, 0])).toBeCloseTo(180, 12);
    expect(headingTowards([0, 0], [10, 10])).toBeCloseTo(-45, 12);
  });

  it('the robot on the contacts sits 200 mm in front of the emitter, facing it', () => {
    const d = dockedPose({ x_mm: 2425, y_mm: 125, heading_deg: -90 });
    expect(d.x_mm).toBeCloseTo(2425, 9);
    expect(d.y_mm).toBeCloseTo(325, 9);
    expect(d.heading_deg).toBe(90);
  });

  it('a click keeps the heading field, a drag points the beams at the release', () => {
    expect(placedBase([1000.4, 2000.6], [1001, 2001], 2, 45)).toEqual({ x_mm: 1000, y_mm: 2001, heading_deg: 45 });
    expect(placedBase([1000, 2000], [1000, 3000], 40, 45)).toEqual({ x_mm: 1000, y_mm: 2000, heading_deg: -90 });
    expect(placedBase([1000, 2000], [0, 2000], 40, 45).heading_deg).toBe(180);
    expect(placedBase([0, 0], [0, 0], 0, -180).heading_deg).toBe(180);
  });

  it('the setting text is x,y,heading', () => {
    expect(poseText({ x_mm: 2425, y_mm: 125.04, heading_deg: -90 })).toBe('2425,125,-90');
  });

  it('red on the base’s left, green on its right, seen from the base', () => {
    // Beams along +x (heading 0): the base's left is up the screen (−y).
    const { red, green, field } = buoySectors({ x_mm: 0, y_mm: 0, heading_deg: 0 });
    const meanY = (pts: [number, number][]): number => pts.slice(1).reduce((a, p) => a + p[1], 0) / (pts.length - 1);
    expect(meanY(red)).toBeLessThan(-500);
    expect(meanY(green)).toBeGreaterThan(500);
    for (const [x, y] of red.slice(1)) expect(Math.hypot(x, y)).toBeCloseTo(2500, 6);
    for (const [x, y] of field.slice(1)) expect(Math.hypot(x, y)).toBeCloseTo(600, 6);
    // The overlap: both reach 6° past the centre line.
    expect(Math.min(...red.slice(1).map(([, y]) => y))).toBeLessThan(0);
    expect(Math.max(...red.slice(1).map(([, y]) => y))).toBeCloseTo(2500 * Math.sin((6 * Math.PI) / 180), 6);
  });
});
