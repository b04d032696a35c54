// Task files (web/src/ui/editors/task-file.ts): what is saved loads back the same, and every kind of
// bad field is named with what is allowed, nothing loaded. The registry's own checks are stubbed here;
// tests/integration/map-files-wasm.test.ts runs the real ones.
import { describe, expect, it } from 'vitest';
import { parseTaskFile, taskFileText, TaskFileError, type TaskCheck } from '../../web/src/ui/editors/task-file';

const known: TaskCheck = (name, params) => {
  if (!['test-move', 'spline-navigation', 'discovery'].includes(name)) return `unknown task "${name}"`;
  if (name === 'test-move' && Number(params.size_mm) > 5000) return `size_mm = ${String(params.size_mm)} is outside [100, 5000] mm`;
  return null;
};

function problems(text: string): string[] {
  try {
    parseTaskFile(text, known);
  } catch (e) {
    expect(e).toBeInstanceOf(TaskFileError);
    return (e as TaskFileError).problems;
  }
  throw new Error('the file was accepted');
}

describe('task files', () => {
  it('round-trips the queue with its parameters and the nav points', () => {
    const tasks = [
      { name: 'test-move', params: { pattern: 'square', size_mm: '600', speed_mm_s: 250 } },
      { name: 'spline-navigation', params: { nav: [[1500, 1900], [2200, 2300]] as [number, number][] } },
      { name: 'discovery', params: {} },
    ];
    const nav: [number, number][] = [[100.5, -20], [3000, 4000]];
    const text = taskFileText(tasks, nav, new Date('2026-12-16T21:00:00Z'));
    const back = parseTaskFile(text, known);
    expect(back.format).toBe('emss-tasks');
    expect(back.version).toBe(1);
    expect(back.saved_at).toBe('2026-12-16T21:00:00.000Z');
    expect(back.tasks).toEqual(tasks);
    expect(back.nav_points_mm).toEqual(nav);
    expect(taskFileText(back.tasks, back.nav_points_mm, new Date('2026-12-16T21:00:00Z'))).toBe(text);
  });

  it('names every bad field and what is allowed', () => {
    const good = JSON.parse(taskFileText([{ name: 'test-move', params: { size_mm: '600' } }], [[1, 2]])) as Record<string, unknown>;
    const bad = (patch: Record<string, unknown>): string => JSON.stringify({ ...good, ...patch });
    expect(problems('{not json')[0]).toMatch(/^it is not JSON/);
    expect(problems('[1]')[0]).toBe('it is [1], not an object { "format": "emss-tasks", … }');
    expect(problems(bad({ format: 'tasks' }))).toEqual(['format is "tasks"; allowed "emss-tasks"']);
    expect(problems(bad({ version: 2 }))).toEqual(['version is 2; allowed 1']);
    expect(problems(bad({ version: undefined }))).toEqual(['version is missing; allowed 1']);
    expect(problems(bad({ tasks: 'all' }))).toEqual(['tasks is "all"; allowed a list of { "name", "params" }']);
    expect(problems(bad({ tasks: [{ name: 'fly', params: {} }] }))).toEqual(['tasks[0] (fly): unknown task "fly"']);
    expect(problems(bad({ tasks: [{ name: 'test-move', params: { size_mm: 9000 } }] }))).toEqual(['tasks[0] (test-move): size_mm = 9000 is outside [100, 5000] mm']);
    expect(problems(bad({ tasks: [{ name: 7 }] }))).toEqual(['tasks[0].name is 7; allowed a task name']);
    expect(problems(bad({ tasks: [{ name: 'discovery', params: [1] }] }))).toEqual(['tasks[0].params is [1]; allowed an object { parameter: value }']);
    expect(problems(bad({ tasks: [{ name: 'discovery', params: { max_s: { a: 1 } } }] }))).toEqual([
      'tasks[0] (discovery).params.max_s is {"a":1}; allowed a number, a text or a list of [x_mm, y_mm]',
    ]);
    expect(problems(bad({ nav_points_mm: [[1, 2], [3], 'x'] }))).toEqual([
      'nav_points_mm[1] is [3]; allowed [x_mm, y_mm], two finite numbers',
      'nav_points_mm[2] is "x"; allowed [x_mm, y_mm], two finite numbers',
    ]);
    // Several problems at once are all named.
    expect(problems(bad({ format: 'x', version: 0, tasks: [{ name: 'fly' }, { name: 'discovery' }] }))).toHaveLength(3);
  });
});
