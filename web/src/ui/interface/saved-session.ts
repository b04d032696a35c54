// The Interface's session, saved to IndexedDB as it goes so a reload or a crash loses nothing: the
// settings, the chosen map (a bundled name, or the user's own PNG bytes and scale), the robot's last
// tracked pose, the History panel's lines, the task queue (task names and parameters) and the Core's
// heat and robot maps (one binary blob from the Core's `export_maps`, fetched from the core worker when
// the maps changed and saved on the same 2 s throttle; Restore hands it to the new Core at connect,
// which imports it before its first frame). One record, versioned and validated on load: a record that
// does not validate is deleted with a message, never applied in part (the maps blob itself is
// validated by the Core on import, which refuses a bad one naming what is wrong).
import type { LogEntry, Pose } from '../../core/types';
import type { SettingValue } from '../editors/settings-store';

export const SESSION_VERSION = 1;
export const SESSION_KEY = 'session';
/** The History lines kept with the session (the newest). */
export const SAVED_LOG_LINES = 500;
export const SAVE_INTERVAL_MS = 2000;

export type SavedMap = { kind: 'bundled'; name: string } | { kind: 'own'; name: string; mm_per_px: number; png: Uint8Array };

/** The Core's maps blob (`RobotCore.exportMaps`) and the page's map versions when it was taken. */
export interface SavedMaps {
  blob: Uint8Array;
  heat_version: number;
  exploration_version: number;
}

export interface SavedTask {
  name: string;
  params: Record<string, unknown>;
}

export interface SavedSession {
  version: typeof SESSION_VERSION;
  saved_wall_ms: number;
  transport: 'emulator' | 'serial';
  /** The Settings store's overrides (`{ key: value }`), re-validated by the store on restore. */
  settings: Record<string, SettingValue>;
  map: SavedMap | null;
  pose: Pose | null;
  log: LogEntry[];
  tasks: SavedTask[];
  /** The heat and robot maps; absent in a record saved before maps were kept, or before a Core had any. */
  maps?: SavedMaps;
}

/** Where the record lives: IndexedDB in the page, a Map in the unit tests. */
export interface RecordStore {
  get(key: string): Promise<unknown>;
  put(key: string, value: unknown): Promise<void>;
  delete(key: string): Promise<void>;
}

export class MemoryRecordStore implements RecordStore {
  readonly data = new Map<string, unknown>();
  async get(key: string): Promise<unknown> {
    return structuredClone(this.data.get(key));
  }
  async put(key: string, value: unknown): Promise<void> {
    this.data.set(key, structuredClone(value));
  }
  async delete(key: string): Promise<void> {
    this.data.delete(key);
  }
}

/** A promise wrapper over one IndexedDB object store (no library: three calls need no dependency). */
export function idbStore(idb: IDBFactory, dbName = 'emss', storeName = 'session'): RecordStore {
  let opened: Promise<IDBDatabase> | null = null;
  const db = (): Promise<IDBDatabase> =>
    (opened ??= new Promise<IDBDatabase>((resolve, reject) => {
      const req = idb.open(dbName, 1);
      req.onupgradeneeded = () => req.result.createObjectStore(storeName);
      req.onsuccess = () => resolve(req.result);
      req.onerror = () => reject(req.error ?? new Error(`IndexedDB ${dbName} could not be opened`));
      req.onblocked = () => reject(new Error(`IndexedDB ${dbName} is blocked by another tab`));
    }));
  const run = async <T>(mode: IDBTransactionMode, f: (s: IDBObjectStore) => IDBRequest<T>): Promise<T> => {
    const tx = (await db()).transaction(storeName, mode);
    const req = f(tx.objectStore(storeName));
    return new Promise<T>((resolve, reject) => {
      tx.oncomplete = () => resolve(req.result);
      tx.onerror = () => reject(tx.error ?? req.error ?? new Error('IndexedDB transaction failed'));
      tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
    });
  };
  return {
    get: (key) => run('readonly', (s) => s.get(key)),
    put: async (key, value) => void (await run('readwrite', (s) => s.put(value, key))),
    delete: async (key) => void (await run('readwrite', (s) => s.delete(key))),
  };
}

// ── validation ─────────────────────────────────────────────────────────────
type Check<T> = { ok: true; value: T } | { ok: false; error: string };

const isObj = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);
const isNum = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);
const LEVELS = new Set(['info', 'warning', 'error', 'collision', 'mode']);

function pose(v: unknown): Pose | null | undefined {
  if (v === null) return null;
  if (isObj(v) && isNum(v.x_mm) && isNum(v.y_mm) && isNum(v.heading_deg)) return { x_mm: v.x_mm, y_mm: v.y_mm, heading_deg: v.heading_deg };
  return undefined;
}

/** The record as read back; anything malformed is an error naming what is wrong. */
export function validateSession(raw: unknown): Check<SavedSession> {
  const bad = (why: string): Check<SavedSession> => ({ ok: false, error: `the saved session is unreadable (${why})` });
  if (!isObj(raw)) return bad('not an object');
  if (raw.version !== SESSION_VERSION) return bad(`version ${String(raw.version)}, this page reads version ${SESSION_VERSION}`);
  if (!isNum(raw.saved_wall_ms)) return bad('no save time');
  if (raw.transport !== 'emulator' && raw.transport !== 'serial') return bad(`transport ${String(raw.transport)}`);
  if (!isObj(raw.settings)) return bad('settings are not a { key: value } object');
  for (const [k, v] of Object.entries(raw.settings)) {
    if (!['boolean', 'number', 'string'].includes(typeof v)) return bad(`setting ${k} is not a boolean, number or text`);
  }
  let map: SavedMap | null = null;
  if (raw.map !== null) {
    const m = raw.map;
    if (isObj(m) && m.kind === 'bundled' && typeof m.name === 'string') map = { kind: 'bundled', name: m.name };
    else if (isObj(m) && m.kind === 'own' && typeof m.name === 'string' && isNum(m.mm_per_px) && m.png instanceof Uint8Array) {
      map = { kind: 'own', name: m.name, mm_per_px: m.mm_per_px, png: m.png };
    } else return bad('the map is neither a bundled map nor an own PNG');
  }
  const p = pose(raw.pose);
  if (p === undefined) return bad('the pose is not { x_mm, y_mm, heading_deg }');
  if (!Array.isArray(raw.log)) return bad('the log is not a list');
  const log: LogEntry[] = [];
  for (const e of raw.log) {
    if (!(isObj(e) && isNum(e.time_ms) && typeof e.message === 'string' && typeof e.level === 'string' && LEVELS.has(e.level))) return bad('a log line is malformed');
    log.push({ time_ms: e.time_ms, wall_ms: isNum(e.wall_ms) ? e.wall_ms : null, level: e.level as LogEntry['level'], source: typeof e.source === 'string' ? e.source : '', message: e.message });
  }
  if (!Array.isArray(raw.tasks)) return bad('the task queue is not a list');
  const tasks: SavedTask[] = [];
  for (const t of raw.tasks) {
    if (!(isObj(t) && typeof t.name === 'string' && isObj(t.params))) return bad('a queued task has no name or parameters');
    tasks.push({ name: t.name, params: t.params });
  }
  let maps: SavedMaps | undefined;
  if (raw.maps !== undefined && raw.maps !== null) {
    const m = raw.maps;
    if (!(isObj(m) && m.blob instanceof Uint8Array && isNum(m.heat_version) && isNum(m.exploration_version))) return bad('the maps are not { blob: bytes, heat_version, exploration_version }');
    maps = { blob: m.blob, heat_version: m.heat_version, exploration_version: m.exploration_version };
  }
  const value: SavedSession = { version: SESSION_VERSION, saved_wall_ms: raw.saved_wall_ms, transport: raw.transport, settings: raw.settings as Record<string, SettingValue>, map, pose: p, log, tasks };
  if (maps) value.maps = maps;
  return { ok: true, value };
}

/** Reads the saved session: null when there is none; a corrupt one is deleted and `note` says why. */
export async function loadSession(store: RecordStore): Promise<{ session: SavedSession | null; note: string | null }> {
  let raw: unknown;
  try {
    raw = await store.get(SESSION_KEY);
  } catch (e) {
    return { session: null, note: `The saved session could not be read: ${(e as Error).message ?? String(e)}` };
  }
  if (raw === undefined) return { session: null, note: null };
  const v = validateSession(raw);
  if (v.ok) return { session: v.value, note: null };
  await store.delete(SESSION_KEY).catch(() => undefined);
  return { session: null, note: `${v.error[0]!.toUpperCase()}${v.error.slice(1)}; it was discarded.` };
}

/** "Restore the session of 14:02? (map aws_small_house, pose x 1234 mm, y 567 mm, θ 90°, 3 tasks)" */
export function describeSession(s: SavedSession): string {
  const d = new Date(s.saved_wall_ms);
  const hhmm = `${String(d.getHours()).padStart(2, '0')}:${String(d.getMinutes()).padStart(2, '0')}`;
  const parts = [
    s.map ? `map ${s.map.name}` : s.transport === 'serial' ? 'Create over WebSerial' : 'no map',
    s.pose ? `pose x ${s.pose.x_mm.toFixed(0)} mm, y ${s.pose.y_mm.toFixed(0)} mm, θ ${s.pose.heading_deg.toFixed(0)}°` : 'no pose',
    `${s.tasks.length} task${s.tasks.length === 1 ? '' : 's'}`,
    `${s.log.length} log line${s.log.length === 1 ? '' : 's'}`,
  ];
  if (s.maps) parts.push(`heat and robot maps (${Math.max(1, Math.round(s.maps.blob.length / 1024))} KiB)`);
  return `Restore the session of ${hhmm}? (${parts.join(', ')})`;
}

/**
 * Saves the session every `intervalMs` while `collect` has one (null = nothing worth saving yet) and on
 * `flush` (the page calls it on pagehide). Write errors are reported once each, never thrown.
 */
export class SessionSaver {
  last: SavedSession | null = null;
  private timer: ReturnType<typeof setInterval> | null = null;
  private writing: Promise<void> = Promise.resolve();
  private lastSignature = '';
  private preparing = false;

  /**
   * `prepare`, when given, runs before each timed save (not before `flush`, which must be synchronous
   * enough for pagehide): the page fetches the Core's maps blob there, so `collect` has a fresh one.
   */
  constructor(
    private readonly store: RecordStore,
    private readonly collect: () => SavedSession | null,
    private readonly onError: (message: string) => void,
    private readonly intervalMs = SAVE_INTERVAL_MS,
    private readonly prepare?: () => Promise<void>,
  ) {}

  start(): void {
    this.timer ??= setInterval(() => void this.timed(), this.intervalMs);
  }

  private async timed(): Promise<void> {
    if (this.preparing) return; // a slow core answer: the next interval tries again
    this.preparing = true;
    try {
      await this.prepare?.();
    } catch {
      // no fresh maps this time; the session is saved with the last ones
    } finally {
      this.preparing = false;
    }
    await this.flush();
  }

  stop(): void {
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
  }

  flush(): Promise<void> {
    const s = this.collect();
    if (!s) return this.writing;
    // Nothing new since the last write (a parked robot, an idle page): no write.
    const sig = signature(s);
    if (sig === this.lastSignature) return this.writing;
    this.lastSignature = sig;
    this.writing = this.writing
      .then(() => this.store.put(SESSION_KEY, s))
      .then(() => void (this.last = s))
      .catch((e: unknown) => this.onError(`The session could not be saved: ${(e as Error).message ?? String(e)}`));
    return this.writing;
  }

  async discard(): Promise<void> {
    this.last = null;
    this.lastSignature = '';
    await this.writing;
    await this.store.delete(SESSION_KEY).catch(() => undefined);
  }
}

/** What tells two saves apart, cheaply: everything but the time, the log by its length and last line. */
function signature(s: SavedSession): string {
  const last = s.log[s.log.length - 1];
  return JSON.stringify([s.transport, s.settings, s.map?.kind, s.map?.name, s.map?.kind === 'own' ? s.map.png.length : 0, s.pose, s.log.length, last?.time_ms, last?.message, s.tasks, s.maps?.heat_version, s.maps?.exploration_version, s.maps?.blob.length]);
}
