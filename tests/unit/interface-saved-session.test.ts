// The saved session's format (saved-session.ts): versioned, validated on load, a corrupt record is
// discarded with a message and never applied; the saver writes what `collect` gives and nothing before.
import { afterEach, describe, expect, it, vi } from 'vitest';
import {
  describeSession, loadSession, MemoryRecordStore, SESSION_KEY, SESSION_VERSION, SessionSaver, validateSession, type SavedSession,
} from '../../web/src/ui/interface/saved-session';

function session(over: Partial<SavedSession> = {}): SavedSession {
  return {
    version: SESSION_VERSION,
    saved_wall_ms: new Date(2026, 0, 2, 14, 2).getTime(),
    transport: 'emulator',
    settings: { 'fluid_drive.speed_mm_s': 250, 'emss_controller.emergency_stop_enabled': false },
    map: { kind: 'bundled', name: 'aws_small_house' },
    pose: { x_mm: 1234.4, y_mm: 567, heading_deg: 90 },
    log: [{ time_ms: 10, wall_ms: 1, level: 'info', source: 'core', message: 'hello' }],
    tasks: [{ name: 'straight-path', params: { x_mm: 1, y_mm: 2 } }, { name: 'test-move', params: {} }, { name: 'discovery', params: {} }],
    ...over,
  };
}

afterEach(() => vi.useRealTimers());

describe('saved session', () => {
  it('round-trips through the store, own PNG bytes included', async () => {
    const store = new MemoryRecordStore();
    const own = session({ map: { kind: 'own', name: 'flat.png', mm_per_px: 20, png: new Uint8Array([1, 2, 3]) } });
    await store.put(SESSION_KEY, own);
    const { session: back, note } = await loadSession(store);
    expect(note).toBeNull();
    expect(back).toEqual(own);
  });

  it('offers the session in words: time, map, pose and the number of tasks', () => {
    expect(describeSession(session())).toBe(
      'Restore the session of 14:02? (map aws_small_house, pose x 1234 mm, y 567 mm, θ 90°, 3 tasks, 1 log line)',
    );
  });

  it('the maps blob round-trips through the store and is named in the offer', async () => {
    const store = new MemoryRecordStore();
    const withMaps = session({ maps: { blob: new Uint8Array(3000).fill(7), heat_version: 12, exploration_version: 34 } });
    await store.put(SESSION_KEY, withMaps);
    const { session: back } = await loadSession(store);
    expect(back).toEqual(withMaps);
    expect(back!.maps!.blob).toBeInstanceOf(Uint8Array);
    expect(describeSession(back!)).toMatch(/1 log line, heat and robot maps \(3 KiB\)\)$/);
    // A record saved before maps were kept still loads, with no maps.
    const old = session();
    await store.put(SESSION_KEY, old);
    expect((await loadSession(store)).session!.maps).toBeUndefined();
  });

  it('the saver fetches fresh maps before each timed save, and a changed map is written again', async () => {
    vi.useFakeTimers();
    const store = new MemoryRecordStore();
    let version = 1;
    let current: SavedSession = session();
    const prepare = async () => {
      current = session({ maps: { blob: new Uint8Array([version]), heat_version: version, exploration_version: 0 } });
    };
    const saver = new SessionSaver(store, () => current, () => undefined, 2000, prepare);
    saver.start();
    await vi.advanceTimersByTimeAsync(2100);
    expect((store.data.get(SESSION_KEY) as SavedSession).maps?.heat_version).toBe(1);
    version = 2;
    await vi.advanceTimersByTimeAsync(2000);
    expect(Array.from((store.data.get(SESSION_KEY) as SavedSession).maps!.blob)).toEqual([2]);
    saver.stop();
  });

  it('nothing saved is no session and no message', async () => {
    expect(await loadSession(new MemoryRecordStore())).toEqual({ session: null, note: null });
  });

  const corrupt: [string, unknown, RegExp][] = [
    ['a string', 'garbage', /not an object/],
    ['another version', { ...session(), version: 99 }, /version 99/],
    ['a pose with NaN', { ...session(), pose: { x_mm: NaN, y_mm: 0, heading_deg: 0 } }, /pose/],
    ['settings as a list', { ...session(), settings: [1, 2] }, /settings/],
    ['a task without params', { ...session(), tasks: [{ name: 'x' }] }, /task/],
    ['a log line without a level', { ...session(), log: [{ time_ms: 1, message: 'm' }] }, /log line/],
    ['an unknown map', { ...session(), map: { kind: 'url', name: 'x' } }, /map/],
    ['maps that are not bytes', { ...session(), maps: { blob: [1, 2], heat_version: 1, exploration_version: 1 } }, /maps are not/],
  ];
  for (const [what, raw, why] of corrupt) {
    it(`a corrupt record (${what}) is discarded with a message, never a crash`, async () => {
      const store = new MemoryRecordStore();
      await store.put(SESSION_KEY, raw);
      const r = await loadSession(store);
      expect(r.session).toBeNull();
      expect(r.note).toMatch(why);
      expect(r.note).toMatch(/discarded/);
      expect(store.data.has(SESSION_KEY)).toBe(false);
    });
  }

  it('a store that fails to read gives a message, not an exception', async () => {
    const store = new MemoryRecordStore();
    store.get = async () => {
      throw new Error('disk gone');
    };
    expect((await loadSession(store)).note).toMatch(/disk gone/);
  });

  it('validation keeps only the known fields', () => {
    const v = validateSession({ ...session(), extra: 'x' });
    expect(v.ok && 'extra' in v.value).toBe(false);
  });

  it('the saver writes every interval once there is a session, and on flush', async () => {
    vi.useFakeTimers();
    const store = new MemoryRecordStore();
    let current: SavedSession | null = null;
    const errors: string[] = [];
    const saver = new SessionSaver(store, () => current, (m) => errors.push(m), 2000);
    saver.start();
    await vi.advanceTimersByTimeAsync(2500);
    expect(store.data.has(SESSION_KEY)).toBe(false); // nothing worth saving yet
    current = session({ pose: { x_mm: 1, y_mm: 2, heading_deg: 3 } });
    await vi.advanceTimersByTimeAsync(2000);
    expect((store.data.get(SESSION_KEY) as SavedSession).pose).toEqual({ x_mm: 1, y_mm: 2, heading_deg: 3 });
    current = session({ pose: { x_mm: 5, y_mm: 6, heading_deg: 7 } });
    await saver.flush(); // pagehide
    expect((store.data.get(SESSION_KEY) as SavedSession).pose).toEqual({ x_mm: 5, y_mm: 6, heading_deg: 7 });
    expect(saver.last?.pose?.x_mm).toBe(5);
    await saver.discard();
    expect(store.data.has(SESSION_KEY)).toBe(false);
    saver.stop();
    expect(errors).toEqual([]);
  });

  it('a failing write is reported, not thrown', async () => {
    const store = new MemoryRecordStore();
    store.put = async () => {
      throw new Error('quota exceeded');
    };
    const errors: string[] = [];
    const saver = new SessionSaver(store, () => session(), (m) => errors.push(m));
    await saver.flush();
    expect(errors.join()).toMatch(/could not be saved: quota exceeded/);
  });
});

describe('saved session writes', () => {
  it('an unchanged session is not written again', async () => {
    const store = new MemoryRecordStore();
    let puts = 0;
    const put = store.put.bind(store);
    store.put = async (k, v) => {
      puts++;
      await put(k, v);
    };
    let s = session();
    const saver = new SessionSaver(store, () => ({ ...s, saved_wall_ms: Date.now() }), () => undefined);
    await saver.flush();
    await saver.flush();
    expect(puts).toBe(1);
    s = session({ pose: { x_mm: 9, y_mm: 9, heading_deg: 9 } });
    await saver.flush();
    expect(puts).toBe(2);
  });
});
