// The Interface page's controls that are settings of the core's schema (config.rs): the controller
// and tracker choice, the emulator's noise and seed, the joystick's ramp, the block-drive steps and
// the grid. The page shows each from the user's settings (the Settings Editor's store), a change on
// the page is validated by the core and saved like one in the editor, and a change in the editor
// shows on the page. Nothing here holds a default of its own: the schema's are the only ones.
import { settle, type SettingKind, type SettingValue, type SettingsStore } from '../editors/settings-store';

/** The schema keys the page reads (core-rs/engine/tests/settings_readers.rs counts these as readers). */
export const PAGE_KEYS = {
  controller: 'controller.kind',
  tracker: 'tracker.kind',
  noise: 'emulator.noise',
  seed: 'emulator.seed',
  accel: 'fluid_drive.acceleration_per_s',
  decel: 'fluid_drive.deceleration_per_s',
  blockDistance: 'block_drive.distance_mm',
  blockSpeed: 'block_drive.speed_mm_s',
  blockAngle: 'block_drive.angle_deg',
  blockTurnSpeed: 'block_drive.turn_speed_deg_s',
  grid: 'general.grid_size_mm',
} as const;

export type PageKey = (typeof PAGE_KEYS)[keyof typeof PAGE_KEYS];

/** What `bind` needs of an element: a number/checkbox input or a select. */
export interface BindableControl {
  type: string;
  value: string;
  checked?: boolean;
  min?: string;
  max?: string;
  title: string;
  disabled: boolean;
  addEventListener(type: 'change', fn: () => void): void;
}

export class PageSettings {
  constructor(private readonly store: SettingsStore, private readonly warn: (message: string) => void) {
    for (const key of Object.values(PAGE_KEYS)) {
      if (!store.spec(key)) throw new Error(`the page's setting ${key} is not in the core's schema`);
    }
  }

  number(key: PageKey): number {
    const v = this.store.value(key);
    return typeof v === 'number' ? v : NaN;
  }

  bool(key: PageKey): boolean {
    return this.store.value(key) === true;
  }

  text(key: PageKey): string {
    return String(this.store.value(key) ?? '');
  }

  kind(key: PageKey): SettingKind {
    return this.store.spec(key)!.kind;
  }

  /**
   * Shows `key` in `control` and saves the user's changes to it; a value the core refuses is put back
   * and the core's message logged. `apply` runs with the effective value now and after every change
   * (from the page or the Settings Editor).
   */
  bind(control: BindableControl, key: PageKey, apply?: (v: SettingValue) => void): void {
    const spec = this.store.spec(key)!;
    const checkbox = control.type === 'checkbox';
    if (control.type === 'number' && (spec.kind.type === 'float' || spec.kind.type === 'int')) {
      control.min = String(spec.kind.min);
      control.max = String(spec.kind.max);
    }
    control.title = `${key} — ${spec.description}. Saved with the settings; ${spec.applies === 'now' ? 'takes effect at once' : 'takes effect at the next connect'}.`;
    const show = (): void => {
      const v = this.store.value(key)!;
      if (checkbox) control.checked = v === true;
      else control.value = String(v);
      apply?.(v);
    };
    control.addEventListener('change', () => {
      settle(this.store.request(key, checkbox ? String(control.checked) : control.value), (r) => {
        if (r.ok) return;
        if (!r.declined) this.warn(r.error);
        show();
      });
    });
    this.store.onChange((changed) => {
      if (key in changed) show();
    });
    control.disabled = false;
    show();
  }
}
