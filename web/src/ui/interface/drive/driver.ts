// Merges the three ways of driving — on-screen joystick, keyboard (arrows/WASD, Space/Escape = E-STOP),
// gamepad (left stick, button 1 = E-STOP) — into one ramped pair of yokes sent to the core worker.
import { deadzone, exclusiveOf, ramp, yokesFromKeys, type RampSettings, type Yokes } from './yoke';
import type { JoystickWidget } from './joystick';

export const GAMEPAD_ESTOP_BUTTON = 1; // B on an Xbox-style pad, ○ on a PlayStation pad
const GAMEPAD_DEADZONE = 0.12;
/**
 * How often a held control is repeated. The Core is a dead-man's switch: it drops a deflection that
 * is not repeated within 300 ms (`MANUAL_DEADMAN_MS`), so a hidden tab or a stalled page stops the robot.
 */
export const RESEND_MS = 100;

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
    // Keys released while the window had no focus never send keyup, and a hidden tab gets no
    // animation frames: let go of everything and tell the core at once.
    win.addEventListener('blur', () => this.release());
    win.document.addEventListener('visibilitychange', () => {
      if (win.document.hidden) this.release();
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
    // A held control is repeated: the core stops a deflection it does not hear again within 300 ms.
    if (changed || (nowMs - this.lastSentMs >= RESEND_MS && (this.current.x || this.current.y))) {
      this.sent = { ...this.current };
      this.lastSentMs = nowMs;
      this.sinks.yokes(this.sent);
    }
  }

  /** Lets go of every control and sends a zero yoke now (not at the next frame, which may never come). */
  release(): void {
    this.held.clear();
    this.joystick.release();
    this.current = { x: 0, y: 0 };
    this.joystick.show(this.current);
    if (this.sent.x || this.sent.y) {
      this.sent = { x: 0, y: 0 };
      this.sinks.yokes(this.sent);
    }
  }

  private key(e: KeyboardEvent, down: boolean): void {
    // Escape stops from anywhere, also while typing in a field.
    if (e.code === 'Escape') {
      if (down) this.sinks.emergencyStop();
      e.preventDefault();
      return;
    }
    const t = e.target as HTMLElement | null;
    if (t && /^(INPUT|SELECT|TEXTAREA)$/.test(t.tagName) && (t as HTMLInputElement).type !== 'checkbox') return;
    if (e.code === 'Space') {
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
