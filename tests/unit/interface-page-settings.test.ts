// The Interface page's setting controls (web/src/ui/interface/page-settings.ts) against the real core's
// schema and validation: each page key is in the schema, a control shows the setting, a change on the
// page is saved like one in the Settings Editor, a refused value is put back, and an editor change shows.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import { SettingsStore, type KeyValueStorage, type SettingsValidator } from '../../web/src/ui/editors/settings-store';
import { PAGE_KEYS, PageSettings, type BindableControl } from '../../web/src/ui/interface/page-settings';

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

class FakeControl implements BindableControl {
  value = '';
  checked = false;
  min = '';
  max = '';
  title = '';
  disabled = true;
  private fn: (() => void) | null = null;
  constructor(readonly type: string) {}
  addEventListener(_type: 'change', fn: () => void): void {
    this.fn = fn;
  }
  userSets(v: string | boolean): void {
    if (typeof v === 'boolean') this.checked = v;
    else this.value = v;
    this.fn?.();
  }
}

describe('page settings', () => {
  it('every page key is a schema key, with the schema default the page used to hard-code', () => {
    const st = new SettingsStore(wasm, new MemoryStorage());
    const ps = new PageSettings(st, () => undefined);
    for (const k of Object.values(PAGE_KEYS)) expect(st.spec(k), k).toBeDefined();
    expect(ps.number(PAGE_KEYS.grid)).toBe(500);
    expect(ps.number(PAGE_KEYS.blockDistance)).toBe(500);
    expect(ps.number(PAGE_KEYS.accel)).toBe(2.5);
    expect(ps.bool(PAGE_KEYS.noise)).toBe(false);
    expect(ps.number(PAGE_KEYS.seed)).toBe(1);
    expect(ps.text(PAGE_KEYS.controller)).toBe('emss');
  });

  it('a control shows its setting, saves a change, puts back a refused one and follows the editor', () => {
    const storage = new MemoryStorage();
    const st = new SettingsStore(wasm, storage);
    const warnings: string[] = [];
    const ps = new PageSettings(st, (m) => warnings.push(m));
    const dist = new FakeControl('number');
    const applied: unknown[] = [];
    ps.bind(dist, PAGE_KEYS.blockDistance, (v) => applied.push(v));
    expect([dist.value, dist.min, dist.max, dist.disabled]).toEqual(['500', '10', '10000', false]);
    expect(dist.title).toContain('block_drive.distance_mm');
    dist.userSets('750');
    expect(ps.number(PAGE_KEYS.blockDistance)).toBe(750);
    expect(JSON.parse(storage.getItem('emss.settings.v1')!)).toEqual({ 'block_drive.distance_mm': 750 });
    dist.userSets('-3');
    expect(warnings.join()).toContain('block_drive.distance_mm');
    expect(dist.value).toBe('750');
    st.set('block_drive.distance_mm', '120'); // the Settings Editor
    expect(dist.value).toBe('120');
    expect(applied).toEqual([500, 750, 750, 120]);
    const noise = new FakeControl('checkbox');
    ps.bind(noise, PAGE_KEYS.noise);
    expect(noise.checked).toBe(false);
    noise.userSets(true);
    expect(ps.bool(PAGE_KEYS.noise)).toBe(true);
    expect(st.spec(PAGE_KEYS.noise)!.applies).toBe('connect');
  });
});
