// Task files: the Task Manager's queue (each task's name and parameters) and the viewport's nav
// points as one versioned JSON file. Loading checks every field and every task (through the core's
// registry, as the Task Manager would on add) and names each problem; a file with any problem loads
// nothing.

export const TASK_FILE_FORMAT = 'emss-tasks';
export const TASK_FILE_VERSION = 1;

export type TaskParams = Record<string, string | number | boolean | [number, number][]>;

export interface TaskFile {
  format: typeof TASK_FILE_FORMAT;
  version: typeof TASK_FILE_VERSION;
  saved_at: string;
  tasks: { name: string; params: TaskParams }[];
  /** The viewport's nav points, mm in the floor frame (x right, y down). */
  nav_points_mm: [number, number][];
}

/** The file's text for `tasks` (in queue order) and `navPoints`. */
export function taskFileText(tasks: readonly { name: string; params: Record<string, unknown> }[], navPoints: readonly (readonly [number, number])[], now = new Date()): string {
  const file: TaskFile = {
    format: TASK_FILE_FORMAT,
    version: TASK_FILE_VERSION,
    saved_at: now.toISOString(),
    tasks: tasks.map((t) => ({ name: t.name, params: { ...(t.params as TaskParams) } })),
    nav_points_mm: navPoints.map(([x, y]) => [x, y]),
  };
  return `${JSON.stringify(file, null, 1)}\n`;
}

/** Returns null when the Core would queue the task, else why not (the registry's message). */
export type TaskCheck = (name: string, params: TaskParams) => string | null;

export class TaskFileError extends Error {
  constructor(readonly problems: string[]) {
    super(`the task file is not valid: ${problems.join('; ')}`);
    this.name = 'TaskFileError';
  }
}

const isObject = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);
const isPoint = (p: unknown): p is [number, number] => Array.isArray(p) && p.length === 2 && p.every((n) => typeof n === 'number' && Number.isFinite(n));
const shown = (v: unknown): string => (v === undefined ? 'missing' : JSON.stringify(v) ?? String(v));

/** Parses and checks a task file; throws a TaskFileError naming every bad field. */
export function parseTaskFile(text: string, check: TaskCheck): TaskFile {
  let v: unknown;
  try {
    v = JSON.parse(text);
  } catch (e) {
    throw new TaskFileError([`it is not JSON (${(e as Error).message})`]);
  }
  if (!isObject(v)) throw new TaskFileError([`it is ${shown(v)}, not an object { "format": "${TASK_FILE_FORMAT}", … }`]);
  const problems: string[] = [];
  if (v.format !== TASK_FILE_FORMAT) problems.push(`format is ${shown(v.format)}; allowed "${TASK_FILE_FORMAT}"`);
  if (v.version !== TASK_FILE_VERSION) problems.push(`version is ${shown(v.version)}; allowed ${TASK_FILE_VERSION}`);
  const tasks: TaskFile['tasks'] = [];
  if (!Array.isArray(v.tasks)) problems.push(`tasks is ${shown(v.tasks)}; allowed a list of { "name", "params" }`);
  else {
    v.tasks.forEach((t: unknown, i: number) => {
      const at = `tasks[${i}]`;
      if (!isObject(t)) return void problems.push(`${at} is ${shown(t)}; allowed { "name": "…", "params": { … } }`);
      if (typeof t.name !== 'string' || !t.name) return void problems.push(`${at}.name is ${shown(t.name)}; allowed a task name`);
      const params = t.params ?? {};
      if (!isObject(params)) return void problems.push(`${at}.params is ${shown(t.params)}; allowed an object { parameter: value }`);
      for (const [k, p] of Object.entries(params)) {
        const ok = typeof p === 'string' || typeof p === 'boolean' || (typeof p === 'number' && Number.isFinite(p)) || (Array.isArray(p) && p.every(isPoint));
        if (!ok) return void problems.push(`${at} (${t.name}).params.${k} is ${shown(p)}; allowed a number, a text or a list of [x_mm, y_mm]`);
      }
      const why = check(t.name, params as TaskParams);
      if (why) return void problems.push(`${at} (${t.name}): ${why}`);
      tasks.push({ name: t.name, params: params as TaskParams });
    });
  }
  const nav = v.nav_points_mm ?? [];
  const navPoints: [number, number][] = [];
  if (!Array.isArray(nav)) problems.push(`nav_points_mm is ${shown(nav)}; allowed a list of [x_mm, y_mm]`);
  else
    nav.forEach((p: unknown, i: number) => {
      if (isPoint(p)) navPoints.push([p[0], p[1]]);
      else problems.push(`nav_points_mm[${i}] is ${shown(p)}; allowed [x_mm, y_mm], two finite numbers`);
    });
  if (problems.length) throw new TaskFileError(problems);
  return { format: TASK_FILE_FORMAT, version: TASK_FILE_VERSION, saved_at: typeof v.saved_at === 'string' ? v.saved_at : '', tasks, nav_points_mm: navPoints };
}
