// The Settings Editor's store against the real core's validation (the WASM build in Node): values are
// refused with the core's message, persist across a "reload" (a new store on the same storage), imports
// are all-or-nothing, and stale saved values are dropped one by one.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import { STORAGE_KEY, SettingsStore, filterSettings, groupSettings, type KeyValueStorage, type SettingsValidator } from '../../web/src/ui/editors/settings-store';

let wasm: SettingsValidator;
beforeAll(async () => {
  wasm = (await loadWasmInNode()) as unknown as SettingsValidator;
});

class MemoryStorage implements KeyValueStorage {
  data = new Map<string, string>();
  getItem(k: string) {
    return this.data.get(k) ?? null;
  }
  setItem(k: string, v: string) {
    this.data.set(k, v);
  }
  removeItem(k: string) {
    this.data.delete(k);
  }
}

const SPEED = 'fluid_drive.speed_mm_s';
const WATCHDOG = 'controller.watchdog_ms';

function floatSpec(store: SettingsStore, key: string) {
  const s = store.spec(key)!;
  if (s.kind.type !== 'float' && s.kind.type !== 'int') throw new Error(`${key} is not numeric`);
  return { ...s, min: s.kind.min, max: s.kind.max };
}

describe('settings store', () => {
  it('keeps a changed value across a reload and nothing else', () => {
    const storage = new MemoryStorage();
    const a = new SettingsStore(wasm, storage);
    const s = floatSpec(a, SPEED);
    const want = Math.round((s.min + s.max) / 2);
    expect(want).not.toBe(s.default);
    const r = a.set(SPEED, String(want));
    expect(r).toEqual({ ok: true, value: want });
    expect(JSON.parse(storage.getItem(STORAGE_KEY)!)).toEqual({ [SPEED]: want });
    const b = new SettingsStore(wasm, storage); // the page reloaded
    expect(b.value(SPEED)).toBe(want);
    expect(b.isChanged(SPEED)).toBe(true);
    expect(b.value(WATCHDOG)).toBe(b.spec(WATCHDOG)!.default);
  });

  it('refuses an out-of-range value with the core message naming key, value and range', () => {
    const storage = new MemoryStorage();
    const st = new SettingsStore(wasm, storage);
    const s = floatSpec(st, SPEED);
    const r = st.set(SPEED, String(s.max + 1));
    expect(r.ok).toBe(false);
    if (r.ok) return;
    expect(r.error).toContain(SPEED);
    expect(r.error).toContain(String(s.max + 1));
    expect(r.error).toContain(s.allowed);
    expect(st.value(SPEED)).toBe(s.default);
    expect(storage.getItem(STORAGE_KEY)).toBeNull();
    const t = st.set(SPEED, 'fast');
    expect(t.ok).toBe(false);
  });

  it('a broken JSON import changes nothing and names the bad key', () => {
    const storage = new MemoryStorage();
    const st = new SettingsStore(wasm, storage);
    st.set(SPEED, '123');
    const before = storage.getItem(STORAGE_KEY);
    const r = st.importJson(JSON.stringify({ [SPEED]: 200, [WATCHDOG]: -1 }));
    expect(r.ok).toBe(false);
    if (!r.ok) expect(r.error).toMatch(new RegExp(`nothing was changed.*${WATCHDOG.replace('.', '\\.')}`));
    expect(st.value(SPEED)).toBe(123);
    expect(storage.getItem(STORAGE_KEY)).toBe(before);
    expect(st.importText('{ not json').ok).toBe(false);
    expect(st.value(SPEED)).toBe(123);
  });

  it('imports report-style KEY=VALUE with the report names, all or nothing', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    const spec = st.schema.find((s) => s.report_name && (s.kind.type === 'int' || s.kind.type === 'float'))!;
    const kind = spec.kind as { min: number; max: number };
    const v = kind.max;
    const text = `# emssCore.config\n[Section]\n${spec.report_name.replace(/ /g, '_')}=${v}\n`;
    const r = st.importText(text);
    expect(r).toEqual({ ok: true, value: 1 });
    expect(st.value(spec.key)).toBe(v);
    const bad = st.importText(`${text}NO_SUCH_SETTING=1\n`);
    expect(bad.ok).toBe(false);
    if (!bad.ok) expect(bad.error).toContain('NO_SUCH_SETTING');
  });

  it('export then import round-trips every value', () => {
    const a = new SettingsStore(wasm, new MemoryStorage());
    a.set(SPEED, '321');
    a.set(WATCHDOG, '700');
    const exported = a.exportJson();
    const b = new SettingsStore(wasm, new MemoryStorage());
    expect(b.importJson(exported).ok).toBe(true);
    for (const s of a.schema) expect(b.value(s.key)).toEqual(a.value(s.key));
    expect(b.overridesCopy()).toEqual({ [SPEED]: 321, [WATCHDOG]: 700 });
    expect(a.exportKeyValues()).toMatch(/=321\b/);
  });

  it('drops stale saved values one by one and says why', () => {
    const storage = new MemoryStorage();
    storage.setItem(STORAGE_KEY, JSON.stringify({ [SPEED]: 250, 'old.renamed_key': 3, [WATCHDOG]: 1e9 }));
    const st = new SettingsStore(wasm, storage);
    expect(st.value(SPEED)).toBe(250);
    expect(st.value(WATCHDOG)).toBe(st.spec(WATCHDOG)!.default);
    expect(st.loadNotes.join('\n')).toContain('old.renamed_key');
    expect(st.loadNotes.join('\n')).toContain(WATCHDOG);
    expect(JSON.parse(storage.getItem(STORAGE_KEY)!)).toEqual({ [SPEED]: 250 });
    storage.setItem(STORAGE_KEY, '{oops');
    expect(new SettingsStore(wasm, storage).loadNotes[0]).toMatch(/not valid JSON/);
  });

  it('resets one key and all keys, telling listeners the effective value', () => {
    const storage = new MemoryStorage();
    const st = new SettingsStore(wasm, storage);
    const seen: Record<string, unknown>[] = [];
    st.onChange((c) => seen.push(c));
    st.set(SPEED, '310'); // not the default (fluid_drive.speed_mm_s is 300)
    st.set(WATCHDOG, '900');
    st.reset(SPEED);
    expect(st.value(SPEED)).toBe(st.spec(SPEED)!.default);
    expect(seen.at(-1)).toEqual({ [SPEED]: st.spec(SPEED)!.default });
    st.resetAll();
    expect(st.overridesCopy()).toEqual({});
    expect(storage.getItem(STORAGE_KEY)).toBeNull();
    expect(seen.at(-1)).toEqual({ [WATCHDOG]: st.spec(WATCHDOG)!.default });
  });

  it('colours are their own kind: #rrggbb, a bad one refused naming the value and the form', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    const key = 'heat_map.open_area_color';
    expect(st.spec(key)!.kind).toEqual({ type: 'color' });
    expect(st.set(key, '#12AB34')).toEqual({ ok: true, value: '#12ab34' });
    const bad = st.set(key, 'green');
    expect(bad.ok).toBe(false);
    if (!bad.ok) expect(bad.error).toMatch(/"green".*#rrggbb/);
    expect(st.value(key)).toBe('#12ab34');
    expect(st.importJson(JSON.stringify({ [key]: '#00c00' })).ok).toBe(false);
  });

  it('a pose is its own kind: "x_mm,y_mm,heading_deg" or empty, a bad one refused with the allowed text', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    const key = 'home_base.pose';
    expect(st.spec(key)!.kind).toEqual({ type: 'pose' });
    expect(st.spec(key)!.allowed).toContain('x_mm,y_mm,heading_deg');
    expect(st.value(key)).toBe('');
    const ok = st.set(key, '2425, 125, -90');
    expect(ok.ok).toBe(true);
    expect(String(st.value(key)).split(',').map(Number)).toEqual([2425, 125, -90]);
    const bad = st.set(key, '2425,125');
    expect(bad.ok).toBe(false);
    if (!bad.ok) expect(bad.error).toMatch(/2425,125/);
    expect(String(st.value(key)).split(',').map(Number)).toEqual([2425, 125, -90]);
    expect(st.set(key, '').ok).toBe(true);
    expect(st.isChanged(key)).toBe(false);
  });

  it('every setting says whether it applies now or at the next connect', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    for (const s of st.schema) expect(['now', 'connect']).toContain(s.applies);
    expect(st.spec(WATCHDOG)!.applies).toBe('now');
    expect(st.spec('tracker.kind')!.applies).toBe('connect');
    expect(st.spec('emulator.seed')!.applies).toBe('connect');
  });

  it('search matches key, report name and description words; groups keep schema order', () => {
    const st = new SettingsStore(wasm, null);
    const hits = filterSettings(st.schema, 'watchdog');
    expect(hits.map((s) => s.key)).toContain(WATCHDOG);
    expect(hits.every((s) => `${s.key} ${s.report_name} ${s.description}`.toLowerCase().includes('watchdog'))).toBe(true);
    expect(filterSettings(st.schema, '  ')).toHaveLength(st.schema.length);
    expect(filterSettings(st.schema, 'zzqx-nothing')).toHaveLength(0);
    const groups = groupSettings(st.schema);
    expect([...groups.values()].flat()).toHaveLength(st.schema.length);
    expect(groups.get('controller')!.map((s) => s.key)).toContain(WATCHDOG);
  });
});

describe('settings that turn a safety off', () => {
  const ESTOP = 'emss_controller.emergency_stop_enabled';
  it('are applied only when confirmed; declining keeps the old value; harmless ones never ask', async () => {
    const { warnOf, safetiesOff } = await import('../../web/src/ui/interface/safety-settings');
    const st = new SettingsStore(wasm, new MemoryStorage());
    const asked: string[] = [];
    let answer = false;
    st.gate = { warn: warnOf, confirm: async (w) => (asked.push(w), answer) };
    const declined = await st.request(ESTOP, 'false');
    expect(declined).toMatchObject({ ok: false, declined: true });
    expect(st.value(ESTOP)).toBe(true);
    expect(asked[0]).toContain(ESTOP);
    answer = true;
    expect(await st.request(ESTOP, 'false')).toEqual({ ok: true, value: false });
    expect(st.value(ESTOP)).toBe(false);
    expect(safetiesOff((k) => st.value(k), true)).toEqual([expect.stringContaining(ESTOP), expect.stringContaining('Full mode')]);
    const harmless = st.request(ESTOP, 'true'); // turning it back on: answered at once
    expect(harmless).toEqual({ ok: true, value: true });
    expect(asked).toHaveLength(2);
    expect(safetiesOff((k) => st.value(k), false)).toEqual([]);
    answer = false;
    expect(await st.requestImport(`{"${ESTOP}": false}`)).toMatchObject({ ok: false, declined: true });
    expect(st.value(ESTOP)).toBe(true);
  });

  it('the watchdog is refused beyond 1000 ms, naming the value and the range', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    const r = st.set(WATCHDOG, '5000');
    expect(r.ok).toBe(false);
    if (!r.ok) expect(r.error).toMatch(/controller\.watchdog_ms.*5000.*\[50, 1000\] ms/);
  });
});
