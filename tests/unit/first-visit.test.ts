// The first-visit overlay's memory (interface/first-visit.ts): shown until dismissed, then never again;
// a browser without storage never shows it (at every load it would be worse than never); the shortcut
// list names the E-STOP keys first.
import { describe, expect, it } from 'vitest';
import { FIRST_VISIT_KEY, SHORTCUTS, firstVisitSeen, markFirstVisitSeen } from '../../web/src/ui/interface/first-visit';

describe('the first visit', () => {
  it('is seen once dismissed, and only then', () => {
    const items = new Map<string, string>();
    const s = { getItem: (k: string) => items.get(k) ?? null, setItem: (k: string, v: string) => void items.set(k, v) };
    expect(firstVisitSeen(s)).toBe(false);
    markFirstVisitSeen(s);
    expect(items.get(FIRST_VISIT_KEY)).toBe('dismissed');
    expect(firstVisitSeen(s)).toBe(true);
    items.set(FIRST_VISIT_KEY, 'something else');
    expect(firstVisitSeen(s)).toBe(false);
  });

  it('no storage: never shown, and marking it does not throw', () => {
    const broken = { getItem: () => { throw new Error('denied'); }, setItem: () => { throw new Error('denied'); } };
    expect(firstVisitSeen(broken)).toBe(true);
    expect(firstVisitSeen(null)).toBe(true);
    expect(() => markFirstVisitSeen(broken)).not.toThrow();
  });

  it('the shortcut list starts with the E-STOP keys and lists `?` itself', () => {
    expect(SHORTCUTS[0]![0]).toBe('Space, Esc');
    expect(SHORTCUTS[0]![1]).toMatch(/E-STOP/);
    expect(SHORTCUTS.some(([k]) => k === '?')).toBe(true);
  });
});
