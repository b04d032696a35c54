// Typed facade over the core's task and settings bindings (core-rs/wasm/src/tasks.rs and the task
// manager's methods of `Core`): the registry's schemas and the navigation preview on the page's thread,
// the Task Manager's list in the core worker. JSON is parsed into the types generated from the Rust
// structs (core/rust-types/). The settings functions (`settings_*`) are used as the module has them
// (ui/editors/settings-store.ts takes the module itself).
import { fromCoreJson, type Wasm, type WasmCore } from './load';
import type { NavPreview, Pose, TaskInfo, TaskSpec } from './types';

/** Every task with its parameter schema (name, unit, kind with range/choices, default). */
export function taskSpecs(wasm: Wasm): TaskSpec[] {
  return fromCoreJson<TaskSpec[]>(wasm.task_specs_json());
}

/**
 * The navigation curve the Spline Navigation task would plan from `pose` through `points`, with the
 * user's `{ key: value }` setting overrides. Throws the core's message for a bad point or setting.
 */
export function navPreview(wasm: Wasm, points: readonly (readonly [number, number])[], pose: Pose | null, overrides: Record<string, unknown>): NavPreview {
  return fromCoreJson<NavPreview>(wasm.nav_preview_json(JSON.stringify(points), JSON.stringify(pose), JSON.stringify(overrides)));
}

/** The Task Manager's list, one row per task (`tasks::TaskInfo`). */
export function taskList(core: WasmCore): TaskInfo[] {
  return fromCoreJson<TaskInfo[]>(core.tasks_json());
}

/** Null when the Core would queue task `name` with `params` (the registry's checks, default
 *  settings), else the registry's message naming the value and what is allowed (task files). */
export function taskCheck(wasm: Wasm, name: string, params: Record<string, unknown>): string | null {
  try {
    wasm.task_check(name, JSON.stringify(params));
    return null;
  } catch (e) {
    return e instanceof Error ? e.message : String(e);
  }
}
