// The user's settings: overrides of the core's configuration schema, validated by the core's own code
// (the WASM free functions of core-rs/src/wasm/tasks.rs) and kept in localStorage across reloads.
// Only keys the user changed are stored, so a new default in a later build still reaches old users.
// Every import is all-or-nothing: a broken file changes nothing and the message says why.

export type SettingValue = boolean | number | string;

export type SettingKind =
  | { type: 'bool' }
  | { type: 'int'; min: number; max: number }
  | { type: 'float'; min: number; max: number }
  | { type: 'choice'; choices: string[] }
  /** `#rrggbb`; the core refuses anything else. */
  | { type: 'color' }
  /** `x_mm,y_mm,heading_deg`, or empty for "not set" (the core parses and range-checks it). */
  | { type: 'pose' };

/**
 * When a change takes effect: `now` in the running core (no reconnect), or at the next `connect`
 * (read only when a core is created). The core's schema says which, true to what the Core does.
 */
export type SettingApplies = 'now' | 'connect';

/** One row of the core's schema (`config::SettingSpec` + `value` and `allowed`). */
export interface SettingSpec {
  group: string;
  key: string;
  report_name: string;
  unit: string;
  kind: SettingKind;
  default: SettingValue;
  applies: SettingApplies;
  description: string;
  allowed: string;
}

/** The core's validation, as the WASM module exports it (throws the core's message). */
export interface SettingsValidator {
  settings_schema_json(): string;
  settings_parse_value(key: string, text: string): string;
  settings_validate_json(json: string): string;
  settings_validate_key_values(text: string): string;
  settings_export_key_values(json: string): string;
}

export interface KeyValueStorage {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export const STORAGE_KEY = 'emss.settings.v1';

export type Result<T = void> = { ok: true; value: T } | { ok: false; error: string; declined?: true };

/**
 * The page's say on a change before it is applied: `warn` names what the change would turn off (or
 * null for a harmless change), `confirm` asks the user (an in-page dialog) and resolves false to keep
 * the old values. Only `request` and `requestImport` ask; `set` and the imports apply at once.
 */
export interface ChangeGate {
  warn(changes: Record<string, SettingValue>): string | null;
  confirm(warning: string): Promise<boolean>;
}

export class SettingsStore {
  readonly schema: SettingSpec[];
  private readonly byKey = new Map<string, SettingSpec>();
  private overrides: Record<string, SettingValue> = {};
  private readonly listeners = new Set<(changed: Record<string, SettingValue>) => void>();
  /** What loading from storage had to drop (a setting renamed or re-ranged in a newer build). */
  readonly loadNotes: string[] = [];

  constructor(private readonly core: SettingsValidator, private readonly storage: KeyValueStorage | null) {
    this.schema = JSON.parse(core.settings_schema_json()) as SettingSpec[];
    for (const s of this.schema) this.byKey.set(s.key, s);
    this.load();
  }

  /** Called with `{ key: effective value }` of every key that changed. */
  onChange(fn: (changed: Record<string, SettingValue>) => void): () => void {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  spec(key: string): SettingSpec | undefined {
    return this.byKey.get(key);
  }

  value(key: string): SettingValue | undefined {
    return key in this.overrides ? this.overrides[key] : this.byKey.get(key)?.default;
  }

  isChanged(key: string): boolean {
    return key in this.overrides;
  }

  /** The `{ key: value }` overrides, for the Core's constructor. */
  overridesCopy(): Record<string, SettingValue> {
    return { ...this.overrides };
  }

  /** Sets a value from the editor's text; the core's message when it is refused (nothing changes). */
  set(key: string, text: string): Result<SettingValue> {
    let v: SettingValue;
    try {
      v = JSON.parse(this.core.settings_parse_value(key, text)) as SettingValue;
    } catch (e) {
      return { ok: false, error: message(e) };
    }
    this.apply({ [key]: v });
    return { ok: true, value: v };
  }

  /** Asked before a change that turns a safety off (the page sets it); null = never ask. */
  gate: ChangeGate | null = null;

  /**
   * As `set`, the user's change: one that turns a safety off is applied only once the user confirms
   * (`gate`), so the answer is a promise then; a harmless or refused one is answered at once, as `set`.
   */
  request(key: string, text: string): Result<SettingValue> | Promise<Result<SettingValue>> {
    let v: SettingValue;
    try {
      v = JSON.parse(this.core.settings_parse_value(key, text)) as SettingValue;
    } catch (e) {
      return { ok: false, error: message(e) };
    }
    const warning = this.gate?.warn({ [key]: v }) ?? null;
    if (!warning) {
      this.apply({ [key]: v });
      return { ok: true, value: v };
    }
    const old = this.value(key);
    return this.gate!.confirm(warning).then((yes): Result<SettingValue> => {
      if (!yes) return { ok: false, error: `${key} was left at ${String(old)}: the change was not confirmed.`, declined: true };
      this.apply({ [key]: v });
      return { ok: true, value: v };
    });
  }

  /** As `importText`, asking first (`gate`) when the import turns a safety off. */
  requestImport(text: string): Result<number> | Promise<Result<number>> {
    let normalised: Record<string, SettingValue>;
    try {
      const json = text.trimStart().startsWith('{');
      normalised = JSON.parse(json ? this.core.settings_validate_json(text) : this.core.settings_validate_key_values(text)) as Record<string, SettingValue>;
    } catch (e) {
      return { ok: false, error: message(e) };
    }
    const done = (): Result<number> => {
      this.apply(normalised);
      return { ok: true, value: Object.keys(normalised).length };
    };
    const warning = this.gate?.warn(normalised) ?? null;
    if (!warning) return done();
    return this.gate!.confirm(warning).then((yes) => (yes ? done() : { ok: false, error: 'the import was not confirmed; nothing was changed.', declined: true }));
  }

  reset(key: string): void {
    const spec = this.byKey.get(key);
    if (!spec || !(key in this.overrides)) return;
    delete this.overrides[key];
    this.save();
    this.emit({ [key]: spec.default });
  }

  resetAll(): void {
    const changed: Record<string, SettingValue> = {};
    for (const k of Object.keys(this.overrides)) changed[k] = this.byKey.get(k)!.default;
    this.overrides = {};
    this.save();
    if (Object.keys(changed).length) this.emit(changed);
  }

  /** Every setting's effective value, `{ key: value }` (the same shape the import takes). */
  exportJson(): string {
    const all: Record<string, SettingValue> = {};
    for (const s of this.schema) all[s.key] = this.value(s.key)!;
    return JSON.stringify(all, null, 2);
  }

  /** The report's `KEY=VALUE` style, report names where the report had one. */
  exportKeyValues(): string {
    return this.core.settings_export_key_values(JSON.stringify(this.overrides));
  }

  importJson(text: string): Result<number> {
    return this.importWith(() => this.core.settings_validate_json(text));
  }

  importKeyValues(text: string): Result<number> {
    return this.importWith(() => this.core.settings_validate_key_values(text));
  }

  /** Picks the format: a JSON object, otherwise report-style lines. */
  importText(text: string): Result<number> {
    return text.trimStart().startsWith('{') ? this.importJson(text) : this.importKeyValues(text);
  }

  private importWith(validate: () => string): Result<number> {
    let normalised: Record<string, SettingValue>;
    try {
      normalised = JSON.parse(validate()) as Record<string, SettingValue>;
    } catch (e) {
      return { ok: false, error: message(e) };
    }
    this.apply(normalised);
    return { ok: true, value: Object.keys(normalised).length };
  }

  private apply(values: Record<string, SettingValue>): void {
    const changed: Record<string, SettingValue> = {};
    for (const [k, v] of Object.entries(values)) {
      const spec = this.byKey.get(k);
      if (!spec) continue;
      if (sameValue(v, spec.default)) delete this.overrides[k];
      else this.overrides[k] = v;
      changed[k] = v;
    }
    this.save();
    if (Object.keys(changed).length) this.emit(changed);
  }

  private emit(changed: Record<string, SettingValue>): void {
    for (const fn of this.listeners) fn(changed);
  }

  private load(): void {
    const raw = this.storage?.getItem(STORAGE_KEY);
    if (!raw) return;
    let stored: unknown;
    try {
      stored = JSON.parse(raw);
    } catch {
      this.loadNotes.push('The saved settings were not valid JSON and were ignored.');
      return;
    }
    if (typeof stored !== 'object' || stored === null || Array.isArray(stored)) {
      this.loadNotes.push('The saved settings were not a { key: value } object and were ignored.');
      return;
    }
    // Key by key, so one stale entry does not cost the user every other setting.
    for (const [k, v] of Object.entries(stored as Record<string, unknown>)) {
      try {
        const ok = JSON.parse(this.core.settings_validate_json(JSON.stringify({ [k]: v }))) as Record<string, SettingValue>;
        if (k in ok && !sameValue(ok[k]!, this.byKey.get(k)!.default)) this.overrides[k] = ok[k]!;
      } catch (e) {
        this.loadNotes.push(`Saved setting ${k} was dropped: ${message(e)}`);
      }
    }
    if (this.loadNotes.length) this.save();
  }

  private save(): void {
    try {
      if (Object.keys(this.overrides).length) this.storage?.setItem(STORAGE_KEY, JSON.stringify(this.overrides));
      else this.storage?.removeItem(STORAGE_KEY);
    } catch {
      // A full or disabled storage must not break editing; the values still apply to this session.
    }
  }
}

function sameValue(a: SettingValue, b: SettingValue): boolean {
  return typeof a === 'number' && typeof b === 'number' ? a === b : a === b;
}

/** Runs `f` with a result that may come now or later (`SettingsStore.request`). */
export function settle<T>(r: T | Promise<T>, f: (r: T) => void): void {
  if (r instanceof Promise) void r.then(f);
  else f(r);
}

export function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

/** Settings matching a search: key, report name, description, group or unit, case-insensitive. */
export function filterSettings(schema: SettingSpec[], query: string): SettingSpec[] {
  const words = query.toLowerCase().split(/\s+/).filter(Boolean);
  if (!words.length) return schema;
  return schema.filter((s) => {
    const hay = `${s.group} ${s.key} ${s.report_name} ${s.description} ${s.unit}`.toLowerCase();
    return words.every((w) => hay.includes(w));
  });
}

/** Settings in schema order, grouped by their group. */
export function groupSettings(schema: SettingSpec[]): Map<string, SettingSpec[]> {
  const out = new Map<string, SettingSpec[]>();
  for (const s of schema) {
    const g = out.get(s.group) ?? [];
    g.push(s);
    out.set(s.group, g);
  }
  return out;
}
