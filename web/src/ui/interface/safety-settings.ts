// Settings and modes that turn a safety of a real Create off: changing one to its unsafe value asks
// the user first (an in-page dialog, confirm-dialog.ts), and the page shows a banner naming each one
// while it is off. The watchdog has no unsafe value to ask about: the schema caps it at 1000 ms.
import type { SettingValue } from '../editors/settings-store';

export const ESTOP_KEY = 'emss_controller.emergency_stop_enabled';

interface Danger {
  key: string;
  unsafe(v: SettingValue | undefined): boolean;
  /** What is off, for the banner. */
  off: string;
  /** What confirming means, for the dialog. */
  warning: string;
}

export const DANGERS: Danger[] = [
  {
    key: ESTOP_KEY,
    unsafe: (v) => v === false,
    off: `emergency stop on bump and IR disabled (${ESTOP_KEY} = false)`,
    warning:
      `Turning ${ESTOP_KEY} off means the robot no longer stops by itself on a bump or when the IR range ` +
      'finder sees an obstacle inside its buffer. Use it only while watching the robot, with the E-STOP at hand.',
  },
];

export const FULL_MODE_OFF = 'Full mode: the Create’s own cliff and wheel-drop protection is off';
export const FULL_MODE_WARNING =
  'Full mode turns OFF the Create’s own cliff and wheel-drop protection: the robot will drive off a ' +
  'stair edge if told to. Use it only on a flat floor with no drops, while watching the robot.';

/** The warning for changes that turn a safety off, or null when every change is harmless. */
export function warnOf(changes: Record<string, SettingValue>): string | null {
  const w = DANGERS.filter((d) => d.key in changes && d.unsafe(changes[d.key])).map((d) => d.warning);
  return w.length ? w.join('\n\n') : null;
}

/** Every safety that is off now, by name (empty when all are on). */
export function safetiesOff(value: (key: string) => SettingValue | undefined, fullMode: boolean): string[] {
  const out = DANGERS.filter((d) => d.unsafe(value(d.key))).map((d) => d.off);
  if (fullMode) out.push(FULL_MODE_OFF);
  return out;
}
