// The Interface's remembered layout (interface/layout.ts): what is stored comes back, a bad field falls
// back to its default alone (a stale or hand-edited record never breaks the page), and the splits stay
// within their ranges.
import { describe, expect, it } from 'vitest';
import { DATA_PX, LAYOUT_KEY, MAX_VIEWPORTS, SIDE_PX, clearLayout, defaultLayout, loadLayout, parseLayout, saveLayout } from '../../web/src/ui/interface/layout';

class MemoryStorage {
  readonly items = new Map<string, string>();
  getItem(k: string): string | null {
    return this.items.get(k) ?? null;
  }
  setItem(k: string, v: string): void {
    this.items.set(k, v);
  }
  removeItem(k: string): void {
    this.items.delete(k);
  }
}

describe('the Interface layout', () => {
  it('round-trips through storage', () => {
    const s = new MemoryStorage();
    const l = defaultLayout();
    l.tab = 'sensors';
    l.side_px = 400;
    l.data_px = 300;
    l.viewports = [l.viewports[0]!, { layers: { ...l.viewports[0]!.layers, heat: false, grid: false }, follow: false }];
    saveLayout(s, l);
    expect(JSON.parse(s.getItem(LAYOUT_KEY)!)).toEqual(l);
    expect(loadLayout(s)).toEqual(l);
    clearLayout(s);
    expect(loadLayout(s)).toEqual(defaultLayout());
  });

  it('nothing, bad JSON or a non-object gives the defaults', () => {
    for (const t of [null, '', '{', '42', '"x"', 'null', '[]']) expect(parseLayout(t)).toEqual(defaultLayout());
  });

  it('each bad field falls back alone', () => {
    const l = parseLayout(JSON.stringify({ tab: 'Serial; drop', viewports: [{ layers: { heat: false, grid: 'yes', bogus: true }, follow: 1 }], side_px: 'wide', data_px: 300 }));
    expect(l.tab).toBe('history');
    expect(l.viewports).toHaveLength(1);
    expect(l.viewports[0]!.layers).toEqual({ grid: true, physical: true, exploration: true, heat: false, objects: true });
    expect(l.viewports[0]!.follow).toBe(true);
    expect(l.side_px).toBe(SIDE_PX.default);
    expect(l.data_px).toBe(300);
    expect(parseLayout(JSON.stringify({ tab: 'plots' })).tab).toBe('plots'); // a tab the page may have; it opens it only if it exists
  });

  it('splits are clamped to their ranges and viewports to the most the page holds', () => {
    const l = parseLayout(JSON.stringify({ side_px: 10, data_px: 1e9, viewports: Array.from({ length: 9 }, () => ({})) }));
    expect(l.side_px).toBe(SIDE_PX.min);
    expect(l.data_px).toBe(DATA_PX.max);
    expect(l.viewports).toHaveLength(MAX_VIEWPORTS);
    expect(parseLayout(JSON.stringify({ side_px: Number.NaN, viewports: [] })).side_px).toBe(SIDE_PX.default);
    expect(parseLayout(JSON.stringify({ viewports: [] })).viewports).toEqual(defaultLayout().viewports);
  });

  it('a storage that throws gives the defaults and saving does not throw', () => {
    const broken = { getItem: () => { throw new Error('denied'); }, setItem: () => { throw new Error('full'); }, removeItem: () => { throw new Error('denied'); } };
    expect(loadLayout(broken)).toEqual(defaultLayout());
    expect(() => saveLayout(broken, defaultLayout())).not.toThrow();
    expect(() => clearLayout(broken)).not.toThrow();
  });
});
