// The Task Editor's plumbing against the real core in Node: forms generated from the registry's schema,
// editor commands run on a real WASM Core (queue, reorder, remove, errors with the core's message),
// the worker hook's replies, and the page's request/reply client.
import { beforeAll, describe, expect, it, vi } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import { handleEditorMessage, runEditorCommand, type FromCoreEditor, type TaskListReply, type ToCoreEditor, type WasmEditorCore } from '../../web/src/runtime/editor-messages';
import { EditorClient } from '../../web/src/ui/editors/editor-client';
import { progressShown } from '../../web/src/ui/editors/task-editor';
import { allowedText, checkField, formParams, placeholderText, type TaskSpec } from '../../web/src/ui/editors/task-form';

type Wasm = { task_specs_json(): string; Core: new (settings: string) => WasmEditorCore & { free(): void } };
let wasm: Wasm;
let specs: TaskSpec[];
beforeAll(async () => {
  wasm = (await loadWasmInNode()) as unknown as Wasm;
  specs = JSON.parse(wasm.task_specs_json()) as TaskSpec[];
});

const spec = (name: string) => specs.find((s) => s.name === name)!;

describe('task forms from the parameter schema', () => {
  it('shows units and ranges and checks fields against them', () => {
    const tm = spec('test-move');
    const speed = tm.params.find((p) => p.name === 'speed_mm_s')!;
    expect(allowedText(speed)).toBe('20 – 500 mm/s');
    expect(checkField(speed, '501')).toContain('outside 20 – 500 mm/s');
    expect(checkField(speed, 'abc')).toContain('not a number');
    expect(checkField(speed, '')).toBeNull();
    expect(checkField(speed, '250')).toBeNull();
    const pattern = tm.params.find((p) => p.name === 'pattern')!;
    expect(checkField(pattern, 'zigzag')).toContain('square');
    expect(placeholderText(speed, (k) => (k === speed.default_setting ? 180 : undefined))).toBe(`180 (from ${speed.default_setting})`);
    const nav = spec('spline-navigation').params.find((p) => p.name === 'nav')!;
    expect(checkField(nav, '1,2; 3')).toContain('point 2');
    expect(checkField(nav, '1,2; -3.5,4e2')).toBeNull();
  });

  it('an empty points field takes the viewport nav points; empty numbers are left to the core', () => {
    const p = formParams(spec('spline-navigation'), { nav: '', speed_mm_s: '' }, [[1000.4, 2000.6], [3000, 500]]);
    expect(p).toEqual({ nav: [[1000, 2001], [3000, 500]] });
    expect(formParams(spec('spline-navigation'), { nav: '1,2', speed_mm_s: ' 300 ' }, [[9, 9]])).toEqual({ nav: '1,2', speed_mm_s: '300' });
  });
});

describe('editor commands on the real Core', () => {
  it('queues, reorders and removes tasks; the list carries state and progress', () => {
    const core = new wasm.Core('');
    try {
      const a = runEditorCommand(core, { cmd: 'add-task', name: 'straight-path', params: { x_mm: 1000, y_mm: 500 } }) as number;
      const b = runEditorCommand(core, { cmd: 'add-task', name: 'spline-navigation', params: { nav: [[1000, 0], [2000, 500]] } }) as number;
      const c = runEditorCommand(core, { cmd: 'add-task', name: 'test-move', params: { pattern: 'circle', size_mm: '800' } }) as number;
      let l = runEditorCommand(core, { cmd: 'tasks' }) as TaskListReply;
      expect(l.list.map((r) => r.id)).toEqual([a, b, c]);
      expect(l.list.every((r) => r.state === 'Waiting' && r.progress === 0)).toBe(true);
      expect(l.active).toBe(false);
      expect(runEditorCommand(core, { cmd: 'move-task', id: c, index: 0 })).toBe(true);
      expect(runEditorCommand(core, { cmd: 'remove-task', id: a })).toBe(true);
      expect(runEditorCommand(core, { cmd: 'remove-task', id: a })).toBe(false);
      runEditorCommand(core, { cmd: 'start-tasks' });
      l = runEditorCommand(core, { cmd: 'tasks' }) as TaskListReply;
      expect(l.list.map((r) => [r.id, r.name])).toEqual([[c, 'test-move'], [b, 'spline-navigation']]);
      expect(l.active).toBe(true);
      runEditorCommand(core, { cmd: 'clear-tasks' });
      expect((runEditorCommand(core, { cmd: 'tasks' }) as TaskListReply).list).toEqual([]);
    } finally {
      core.free();
    }
  });

  it('a bad parameter is refused with the registry message; settings go through the core checks', () => {
    const core = new wasm.Core('');
    try {
      expect(() => runEditorCommand(core, { cmd: 'add-task', name: 'test-move', params: { speed_mm_s: 900 } })).toThrow(/900.*\[20, 500\] mm\/s/);
      expect(() => runEditorCommand(core, { cmd: 'add-task', name: 'dance', params: {} })).toThrow(/dance.*spline-navigation/);
      expect(() => runEditorCommand(core, { cmd: 'add-task', name: 'spline-navigation', params: {} })).toThrow(/nav/);
      expect(runEditorCommand(core, { cmd: 'set-setting', key: 'fluid_drive.speed_mm_s', text: '250' })).toBe(250);
      expect(() => runEditorCommand(core, { cmd: 'set-setting', key: 'controller.watchdog_ms', text: '5' })).toThrow(/controller\.watchdog_ms.*5/);
      expect(() => runEditorCommand(core, { cmd: 'import-settings', json: '{"controller.watchdog_ms": 5}' })).toThrow(/nothing was changed/);
      const env = runEditorCommand(core, { cmd: 'env-info', x_mm: 100, y_mm: 100 }) as { open: number; collision: number };
      expect(env).toEqual({ open: 0, collision: 0 });
    } finally {
      core.free();
    }
  });

  it('the worker hook replies with the result or the error, and ticks the core after a move command', () => {
    const core = new wasm.Core('');
    const replies: FromCoreEditor[] = [];
    const advance = vi.fn();
    const env = { core: () => ({ wasm: core }) as never, advance, post: (m: FromCoreEditor) => replies.push(m) };
    expect(handleEditorMessage({ type: 'frame', heat_version: 0 }, env)).toBe(false);
    const msg = (id: number, command: ToCoreEditor['command']): ToCoreEditor => ({ type: 'editor', id, command });
    expect(handleEditorMessage(msg(1, { cmd: 'add-task', name: 'straight-path', params: { x_mm: 1, y_mm: 2 }, start: true }), env)).toBe(true);
    expect(replies[0]).toMatchObject({ id: 1, ok: true, result: 1 });
    expect(advance).toHaveBeenCalledTimes(1);
    handleEditorMessage(msg(2, { cmd: 'tasks' }), env);
    expect(advance).toHaveBeenCalledTimes(1);
    expect((replies[1] as { result: TaskListReply }).result.active).toBe(true);
    handleEditorMessage(msg(3, { cmd: 'add-task', name: 'straight-path', params: { x_mm: 1 } }), env);
    expect(replies[2]).toMatchObject({ id: 3, ok: false });
    expect((replies[2] as { error: string }).error).toMatch(/y_mm.*missing/);
    core.free();
    const none = { ...env, core: () => null };
    handleEditorMessage(msg(4, { cmd: 'tasks' }), none);
    expect(replies[3]).toMatchObject({ id: 4, ok: false });
    expect((replies[3] as { error: string }).error).toMatch(/No robot is connected/);
  });
});

describe('editor client', () => {
  it('matches replies to requests by id and rejects with the core message', async () => {
    const sent: ToCoreEditor[] = [];
    const channel = { onEditorReply: null as ((m: FromCoreEditor) => void) | null, sendEditor: (m: ToCoreEditor) => sent.push(m) };
    const client = new EditorClient(channel, 1000);
    const p1 = client.request({ cmd: 'tasks' });
    const p2 = client.request({ cmd: 'stop-tasks' });
    expect(client.inFlight).toBe(2);
    channel.onEditorReply!({ type: 'editor-reply', id: sent[1]!.id, ok: false, error: 'nope' });
    channel.onEditorReply!({ type: 'editor-reply', id: sent[0]!.id, ok: true, result: 42 });
    await expect(p1).resolves.toBe(42);
    await expect(p2).rejects.toThrow('nope');
    expect(client.inFlight).toBe(0);
  });

  it('gives up on a reply that never comes', async () => {
    vi.useFakeTimers();
    try {
      const client = new EditorClient({ onEditorReply: null, sendEditor: () => undefined }, 500);
      const p = client.request({ cmd: 'tasks' });
      const check = expect(p).rejects.toThrow(/did not answer "tasks" within 0.5 s/);
      vi.advanceTimersByTime(501);
      await check;
    } finally {
      vi.useRealTimers();
    }
  });
});

describe("a task row's progress", () => {
  it('reads as a percentage once the task reports one, and as working (no value) while a running task has said nothing', () => {
    expect(progressShown({ state: 'Running', progress: 0 })).toEqual({ value: null, text: '…', title: 'Running; this task has not said how far it is' });
    expect(progressShown({ state: 'Running', progress: 0.426 })).toMatchObject({ value: 0.426, text: '43%' });
    expect(progressShown({ state: 'Waiting', progress: 0 })).toMatchObject({ value: 0, text: '0%' });
    expect(progressShown({ state: 'Finished', progress: 1 })).toMatchObject({ value: 1, text: '100%' });
  });
});
