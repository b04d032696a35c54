// The Task and Settings editors' commands to the Core in the core worker, and the worker's replies.
// A request/reply pair carries an id so the page can await each answer; every error reply carries the
// core's own message (the parameter or setting, the value, the allowed range).
import type { CoreLike } from '../core/robot';
import type { WasmCore } from '../core/load';
import { taskList } from '../core/tasks';
import type { TaskInfo } from '../core/types';

export type EditorCommand =
  | { cmd: 'tasks' }
  | { cmd: 'add-task'; name: string; params: Record<string, unknown>; start?: boolean }
  | { cmd: 'remove-task'; id: number }
  | { cmd: 'move-task'; id: number; index: number }
  | { cmd: 'start-tasks' }
  | { cmd: 'stop-tasks' }
  | { cmd: 'clear-tasks' }
  | { cmd: 'set-setting'; key: string; text: string }
  | { cmd: 'import-settings'; json: string }
  | { cmd: 'reset-settings' }
  | { cmd: 'env-info'; x_mm: number; y_mm: number }
  /** The Core's Dock now: a running mission goes home, else a dock task is queued first and started. */
  | { cmd: 'dock-now' };

export interface ToCoreEditor {
  type: 'editor';
  id: number;
  command: EditorCommand;
}

export type FromCoreEditor = { type: 'editor-reply'; id: number } & ({ ok: true; result: unknown } | { ok: false; error: string });

/** One row of the Task Manager's list (`tasks::TaskInfo`, declared from the Rust struct). */
export type TaskRow = TaskInfo;

export interface TaskListReply {
  list: TaskRow[];
  active: boolean;
}

export function isEditorMessage(m: unknown): m is ToCoreEditor {
  return typeof m === 'object' && m !== null && (m as { type?: unknown }).type === 'editor';
}

export function isEditorReply(m: unknown): m is FromCoreEditor {
  return typeof m === 'object' && m !== null && (m as { type?: unknown }).type === 'editor-reply';
}

/** The generated WASM `Core` (core-rs/wasm/src/core.rs and wasm/tasks.rs), whose methods the editors use. */
export type WasmEditorCore = WasmCore;

/** Commands that change what the robot does: the core is ticked at once so the bytes go out now. */
const MOVES = new Set<EditorCommand['cmd']>(['add-task', 'remove-task', 'start-tasks', 'stop-tasks', 'clear-tasks', 'dock-now']);

/** Runs one command on the core; throws the core's error. */
export function runEditorCommand(c: WasmEditorCore, command: EditorCommand): unknown {
  switch (command.cmd) {
    case 'tasks':
      return { list: taskList(c), active: c.tasks_active() } satisfies TaskListReply;
    case 'add-task': {
      const id = c.add_task(command.name, JSON.stringify(command.params));
      if (command.start) c.start_tasks();
      return id;
    }
    case 'remove-task':
      return c.remove_task(command.id);
    case 'move-task':
      return c.move_task(command.id, Math.max(0, Math.floor(command.index)));
    case 'start-tasks':
      return c.start_tasks();
    case 'stop-tasks':
      return c.stop_tasks();
    case 'clear-tasks':
      return c.clear_tasks();
    case 'set-setting':
      return JSON.parse(c.set_setting(command.key, command.text)) as unknown;
    case 'import-settings':
      return c.import_settings_json(command.json);
    case 'reset-settings':
      return c.reset_all_settings();
    case 'env-info':
      return { open: c.channel_value('open', command.x_mm, command.y_mm), collision: c.channel_value('collision', command.x_mm, command.y_mm) };
    case 'dock-now':
      return c.dock_now();
  }
}

export interface EditorWorkerEnv {
  core(): CoreLike | null;
  /** Ticks the core now (the worker loop's `command`), so a stop or a new task acts at once. */
  advance(): void;
  post(m: FromCoreEditor): void;
}

/** The worker's hook: answers an editor message and returns true, or returns false for any other message. */
export function handleEditorMessage(m: unknown, env: EditorWorkerEnv): boolean {
  if (!isEditorMessage(m)) return false;
  const wasm = env.core()?.wasm;
  if (!wasm) {
    env.post({ type: 'editor-reply', id: m.id, ok: false, error: 'No robot is connected: connect (the emulator or a Create) to use the task manager.' });
    return true;
  }
  let result: unknown;
  try {
    result = runEditorCommand(wasm, m.command);
  } catch (e) {
    // A trap (a panic) is the core failing, not a refused command: it goes on to the worker's error
    // handler, which stops the robot and closes the port (core-worker.ts).
    if (typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError) throw e;
    env.post({ type: 'editor-reply', id: m.id, ok: false, error: String((e as Error).message ?? e) });
    return true;
  }
  if (MOVES.has(m.command.cmd)) env.advance();
  env.post({ type: 'editor-reply', id: m.id, ok: true, result });
  return true;
}
