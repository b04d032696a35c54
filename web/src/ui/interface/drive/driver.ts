// Merges the three ways of driving — on-screen joystick, keyboard (arrows/WASD, Space/Escape = E-STOP),
// gamepad (left stick, button 1 = E-STOP) — into one ramped pair of yokes sent to the core worker.
import { deadzone, exclusiveOf, ramp, yokesFromKeys, type RampSettings, type Yokes } from './yoke';
import type { JoystickWidget } from './joystick';

export const GAMEPAD_ESTOP_BUTTON = 1; // B on an Xbox-style pad, ○ on a PlayStation pad
const GAMEPAD_DEADZONE = 0.12;

export interface DriverSinks {
  yokes(y: Yokes): void;
  emergencyStop(): void;
}

export class Driver {
  settings: RampSettings = { accel_per_s: 2.5, decel_per_s: 5 };
  current: Yokes = { x: 0, y: 0 };
  private held = new Set<string>();
  private lastMs = 0;
  private sent: Yokes = { x: 0, y: 0 };
  private lastSentMs = 0;
  private padEstopDown = false;
  gamepadName = '';

  constructor(
    private readonly win: Window,
    private readonly joystick: JoystickWidget,
    private readonly sinks: DriverSinks,
  ) {
    win.addEventListener('keydown', (e) => this.key(e, true));
    win.addEventListener('keyup', (e) => this.key(e, false));
    // Keys released while the window had no focus never send keyup: forget them.
    win.addEventListener('blur', () => this.held.clear());
    win.document.addEventListener('visibilitychange', () => {
      if (win.document.hidden) this.held.clear();
    });
  }

  /** One step, from the page's animation frame. */
  step(nowMs: number): void {
    const dt = this.lastMs ? Math.min(0.1, (nowMs - this.lastMs) / 1000) : 0;
    this.lastMs = nowMs;
    let target = this.joystick.target;
    const keys = yokesFromKeys(this.held);
    if (keys.x || keys.y) target = this.joystick.exclusive ? exclusiveOf(keys) : keys;
    const pad = this.pollGamepad();
    if (pad && (pad.x || pad.y)) target = pad;
    // Every source ramps by the joystick's acceleration/deceleration (report 5.3.8.2): a key or a pad
    // jumps to full, and the robot should still start and stop gently.
    this.current = ramp(this.current, target, dt, this.settings);
    this.joystick.show(this.current);
    const changed = Math.abs(this.current.x - this.sent.x) > 1e-3 || Math.abs(this.current.y - this.sent.y) > 1e-3;
    // Re-send now and then even when unchanged, so a lost message cannot leave a stale command.
    if (changed || (nowMs - this.lastSentMs > 500 && (this.current.x || this.current.y))) {
      this.sent = { ...this.current };
      this.lastSentMs = nowMs;
      this.sinks.yokes(this.sent);
    }
  }

  private key(e: KeyboardEvent, down: boolean): void {
    const t = e.target as HTMLElement | null;
    if (t && /^(INPUT|SELECT|TEXTAREA)$/.test(t.tagName) && (t as HTMLInputElement).type !== 'checkbox') return;
    if (e.code === 'Space' || e.code === 'Escape') {
      if (down) this.sinks.emergencyStop();
      e.preventDefault();
      return;
    }
    if (!/^(Arrow(Up|Down|Left|Right)|Key[WASD])$/.test(e.code)) return;
    e.preventDefault();
    if (down) this.held.add(e.code);
    else this.held.delete(e.code);
  }

  private pollGamepad(): Yokes | null {
    const nav = this.win.navigator;
    if (typeof nav.getGamepads !== 'function') return null;
    const pad = [...nav.getGamepads()].find((p) => p && p.connected);
    if (!pad) {
      this.gamepadName = '';
      return null;
    }
    this.gamepadName = pad.id;
    const estop = pad.buttons[GAMEPAD_ESTOP_BUTTON]?.pressed ?? false;
    if (estop && !this.padEstopDown) this.sinks.emergencyStop();
    this.padEstopDown = estop;
    // Stick up is axis −1; forward is +y.
    return { x: deadzone(pad.axes[0] ?? 0, GAMEPAD_DEADZONE), y: -deadzone(pad.axes[1] ?? 0, GAMEPAD_DEADZONE) };
  }
}
