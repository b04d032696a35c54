// The Present view's overlay (present/figures.ts): each figure with its unit, "—" for what the robot
// has not sent (never a made-up 0), the worst safety state first, and the waiting line when no
// Interface feeds the view.
import { describe, expect, it } from 'vitest';
import type { BatteryView, CoreSnapshot } from '../../web/src/core/types';
import { clock, oiModeText, presentFigures, safetyText, statusLine, type FigureInput } from '../../web/src/ui/present/figures';

function snap(over: Partial<CoreSnapshot> = {}): CoreSnapshot {
  return {
    time_ms: 0, pose: { x_mm: 1000, y_mm: 2000, heading_deg: 90 }, wheels: { left_mm_s: 180, right_mm_s: 220 }, controller: 'Emss', tracker: 'Arc', mode: 'Joystick',
    emergency_stop: false, emergency_stop_reason: null, watchdog: { tripped: false, reason: null, timeout_ms: 200, frame_age_ms: 0 }, connected: true, full_mode: false,
    sensors: { oi_mode: 2 }, ir_range_mm: null, frames: 10, bad_frames: 0, distance_total_mm: 12_345, block: null, joystick: [0, 0], task_running: true, heat_version: 1,
    exploration_version: 1, exploration_known_cells: 0, battery: null, battery_warning: null, home_base: null, log: [], ...over,
  } as CoreSnapshot;
}

function battery(over: Partial<BatteryView> = {}): BatteryView {
  return { percent: 62.6, charge_mah: 1878, capacity_mah: 3000, voltage_mv: 15_210, current_ma: -1002, temperature_c: 24, charging_state: 'NotCharging', on_home_base: false,
    internal_charger: false, time_left_s: 6720, mah_per_m: 1.39, consumption_measured: true, ...over };
}

function input(over: Partial<FigureInput> = {}): FigureInput {
  return { link: 'connected', live: true, snapshot: snap({ battery: battery() }), task: { name: 'spline-discovery', state: 'Running', progress: 0 }, mapped_m2: 23.46, session_ms: 754_000, ...over };
}

describe('the Present view figures', () => {
  it('say each figure with its unit', () => {
    const f = presentFigures(input());
    expect(f.battery).toMatchObject({ value: '63 %', detail: 'left 1 h 52 min', tone: 'ok' });
    expect(f.speed).toMatchObject({ value: '200 mm/s', detail: '' }); // the mean of the two wheels
    expect(f.mode).toMatchObject({ value: 'Joystick · Safe', detail: 'all clear', tone: 'ok' });
    expect(f.task).toMatchObject({ value: 'spline-discovery', detail: 'running', progress: 0 });
    expect(f.coverage).toMatchObject({ value: '23 m²', detail: '12.3 m driven' });
    expect(f.elapsed.value).toBe('12:34');
  });

  it('small areas keep a decimal, reversing is said, progress is a share', () => {
    const f = presentFigures(input({ mapped_m2: 3.04, snapshot: snap({ wheels: { left_mm_s: -100, right_mm_s: -140 } }), task: { name: 'test-move', state: 'Running', progress: 0.456 } }));
    expect(f.coverage.value).toBe('3.0 m²');
    expect(f.speed).toMatchObject({ value: '120 mm/s', detail: 'reversing' });
    expect(f.task).toMatchObject({ detail: 'running · 46 %', progress: 0.456 });
    expect(f.battery.value).toBe('—'); // no battery packets yet: not 0 %
  });

  it('charging, a low battery and the Core\'s warning get their tone', () => {
    expect(presentFigures(input({ snapshot: snap({ battery: battery({ current_ma: 1480, charging_state: 'Full', on_home_base: true, time_left_s: 2700 }) }) })).battery)
      .toMatchObject({ detail: 'charging (fast) · full in 45 min', tone: 'ok' });
    expect(presentFigures(input({ snapshot: snap({ battery: battery({ percent: 22 }) }) })).battery.tone).toBe('warn');
    expect(presentFigures(input({ snapshot: snap({ battery: battery({ percent: 9 }), battery_warning: 'battery low' }) })).battery.tone).toBe('alert');
  });

  it('an ended task says how it ended, without a progress bar unless it finished', () => {
    const failed = presentFigures(input({ task: { name: 'dock', state: 'Failed', progress: 0.3, reason: 'no beam found' } })).task;
    expect(failed).toMatchObject({ detail: 'failed: no beam found', tone: 'alert', progress: null });
    expect(presentFigures(input({ task: { name: 'dock', state: 'Finished', progress: 1 } })).task).toMatchObject({ detail: 'finished', progress: 1 });
    expect(presentFigures(input({ task: null })).task.value).toBe('no task');
  });

  it('the safety line names the worst thing first', () => {
    expect(safetyText(snap({ emergency_stop: true, emergency_stop_reason: 'collision (right bumper)', sensors: { bump_right: true } }))).toEqual({ text: 'E-STOP: collision (right bumper)', tone: 'alert' });
    expect(safetyText(snap({ watchdog: { tripped: true, reason: 'no sensor frame for 250 ms', timeout_ms: 200, frame_age_ms: 250 } })).text).toBe('watchdog stop: no sensor frame for 250 ms');
    expect(safetyText(snap({ sensors: { cliff_front_left: true, bump_left: true } })).text).toBe('cliff seen');
    expect(safetyText(snap({ sensors: { wheel_drop_caster: true } })).text).toBe('wheel drop');
    expect(safetyText(snap({ sensors: { bump_left: true } }))).toEqual({ text: 'bumper pressed', tone: 'warn' });
    expect(safetyText(snap({ full_mode: true })).tone).toBe('warn');
  });

  it('nothing but dashes when no Interface feeds the view, and the line says what to do', () => {
    const f = presentFigures(input({ live: false }));
    for (const k of ['battery', 'speed', 'mode', 'coverage', 'elapsed'] as const) expect(f[k].value).toBe('—');
    expect(statusLine({ link: 'connected', live: false, snapshot: null })).toMatch(/Waiting for the emss Interface/);
    expect(statusLine({ link: 'connected', live: true, snapshot: snap() })).toBe('Live');
    expect(statusLine({ link: 'idle', live: true, snapshot: null })).toMatch(/no robot connected/);
  });

  it('clock and OI mode words', () => {
    expect(clock(0)).toBe('0:00');
    expect(clock(59_999)).toBe('0:59');
    expect(clock(3_723_000)).toBe('1:02:03');
    expect(clock(null)).toBe('—');
    expect(clock(-5)).toBe('—');
    expect([0, 1, 2, 3, 4, 'x'].map(oiModeText)).toEqual(['Off', 'Passive', 'Safe', 'Full', null, null]);
  });
});
