// The Task Editor (report 5.3.8.5): the Task Manager's queue with live state and progress, a form per
// task generated from its parameter schema, reorder, stop the running task, remove, clear. The list is
// the core's (polled from the worker a few times a second); nothing here decides what runs.
import type { TaskListReply, TaskRow } from '../../runtime/editor-messages';
import type { EditorClient } from './editor-client';
import { buildForm, formParams, type TaskSpec } from './task-form';
import { message } from './settings-store';
import { btn, hIn, named } from '../dom';

export const TASK_POLL_MS = 250;

export interface TaskEditorDeps {
  client: EditorClient;
  specs: TaskSpec[];
  /** The current value of a setting (for "default from setting" placeholders). */
  settingValue(key: string): unknown;
  /** The viewport's nav points (the Nav Point tool), used when a points field is left empty. */
  navPoints(): [number, number][];
  connected(): boolean;
}

export class TaskEditor {
  readonly root: HTMLElement;
  private readonly list: HTMLElement;
  private readonly status: HTMLElement;
  private readonly taskSel: HTMLSelectElement;
  private readonly formHost: HTMLElement;
  private readonly startNow: HTMLInputElement;
  private form: ReturnType<typeof buildForm> | null = null;
  private lastPoll = -Infinity;
  private polling = false;
  rows: TaskRow[] = [];
  active = false;
  /** Name and parameters of every task queued from this page, by the core's id (the saved session's queue). */
  private readonly queuedParams = new Map<number, { name: string; params: Record<string, unknown> }>();

  constructor(private readonly doc: Document, private readonly deps: TaskEditorDeps) {
    this.root = hIn(doc, 'fieldset', { class: 'ed-tasks' });
    this.root.id = 'task-editor';
    this.root.append(hIn(doc, 'legend', {}, 'Task Editor'));
    this.list = hIn(doc, 'div', { class: 'ed-task-list' });
    this.list.setAttribute('role', 'list');
    const controls = hIn(doc, 'div', { class: 'row' });
    controls.append(
      btn('Start queue', () => this.run({ cmd: 'start-tasks' }), { id: 'tasks-start' }, this.doc),
      btn('Stop running task', () => this.run({ cmd: 'stop-tasks' }), { id: 'tasks-stop' }, this.doc),
      btn('Clear', () => this.run({ cmd: 'clear-tasks' }), { id: 'tasks-clear' }, this.doc),
    );
    this.taskSel = hIn(doc, 'select');
    this.taskSel.id = 'task-kind';
    this.taskSel.setAttribute('aria-label', 'Task to add');
    for (const s of deps.specs) this.taskSel.add(new Option(`${s.name} (${s.report_section})`, s.name));
    this.taskSel.addEventListener('change', () => this.showForm());
    this.formHost = hIn(doc, 'div', { class: 'ed-form' });
    this.startNow = hIn(doc, 'input');
    this.startNow.type = 'checkbox';
    this.startNow.checked = true;
    this.startNow.setAttribute('aria-label', 'Start the queue on add');
    const startLabel = hIn(doc, 'label');
    startLabel.append(this.startNow, ' start the queue');
    const add = hIn(doc, 'div', { class: 'row' });
    add.append(btn('Add task', () => void this.add(), { id: 'task-add' }, this.doc), startLabel);
    this.status = hIn(doc, 'div', { class: 'ed-status' });
    this.status.setAttribute('role', 'status');
    this.status.id = 'task-status';
    const addBox = hIn(doc, 'div', { class: 'ed-add' });
    addBox.append(hIn(doc, 'div', { class: 'row' }), this.formHost, add);
    addBox.firstElementChild!.append('Add ', this.taskSel);
    this.root.append(this.list, controls, addBox, this.status);
    this.showForm();
    this.render();
  }

  /** Called every displayed frame; polls the core's list at TASK_POLL_MS. */
  frame(nowMs: number): void {
    if (!this.deps.connected()) {
      if (this.rows.length) {
        this.rows = [];
        this.render();
      }
      return;
    }
    if (this.polling || nowMs - this.lastPoll < TASK_POLL_MS) return;
    this.lastPoll = nowMs;
    void this.refresh();
  }

  async refresh(): Promise<void> {
    this.polling = true;
    try {
      const r = await this.deps.client.request<TaskListReply>({ cmd: 'tasks' });
      this.rows = r.list;
      this.active = r.active;
      this.render();
    } catch {
      // Not connected yet or a reconnect in progress; the next poll tries again.
    } finally {
      this.polling = false;
    }
  }

  /** Queues a task (the Task tool and the form both come here); resolves with its id. */
  async addTask(name: string, params: Record<string, unknown>, start: boolean): Promise<number | null> {
    try {
      const id = await this.deps.client.request<number>({ cmd: 'add-task', name, params, start });
      this.queuedParams.set(id, { name, params });
      this.say(`Queued ${name} as task ${id}${start ? '' : ' (press Start queue to run it)'}.`, false);
      await this.refresh();
      return id;
    } catch (e) {
      this.say(`Could not add ${name}: ${message(e)}`, true);
      return null;
    }
  }

  /** The tasks still to do (waiting or running), as names and parameters, in queue order. */
  pending(): { name: string; params: Record<string, unknown> }[] {
    return this.rows
      .filter((r) => r.state === 'Waiting' || r.state === 'Running')
      .flatMap((r) => {
        const q = this.queuedParams.get(r.id);
        return q ? [q] : [];
      });
  }

  private async add(): Promise<void> {
    const spec = this.deps.specs.find((s) => s.name === this.taskSel.value);
    if (!spec || !this.form) return;
    const problem = this.form.check();
    if (problem) return this.say(problem, true);
    await this.addTask(spec.name, formParams(spec, this.form.read(), this.deps.navPoints()), this.startNow.checked);
  }

  private showForm(): void {
    const spec = this.deps.specs.find((s) => s.name === this.taskSel.value);
    this.form = spec ? buildForm(this.doc, this.formHost, spec, (k) => this.deps.settingValue(k)) : null;
    if (spec) this.formHost.prepend(Object.assign(hIn(this.doc, 'div'), { className: 'ed-desc', textContent: spec.description }));
  }

  private async run(command: Parameters<EditorClient['request']>[0]): Promise<void> {
    try {
      await this.deps.client.request(command);
      await this.refresh();
    } catch (e) {
      this.say(message(e), true);
    }
  }

  private render(): void {
    const doc = this.doc;
    if (!this.rows.length) {
      const empty = hIn(doc, 'div');
      empty.className = 'ed-empty';
      empty.textContent = this.deps.connected() ? 'No tasks queued.' : 'Connect to use the task manager.';
      this.list.replaceChildren(empty);
      return;
    }
    this.list.replaceChildren(
      ...this.rows.map((r, i) => {
        const row = hIn(doc, 'div');
        row.className = 'ed-task';
        row.setAttribute('role', 'listitem');
        row.dataset.taskId = String(r.id);
        row.dataset.state = r.state;
        const label = hIn(doc, 'span');
        label.className = 'ed-task-name';
        label.textContent = `${r.id}. ${r.name}`;
        const state = hIn(doc, 'span');
        state.className = 'ed-task-state';
        state.textContent = 'reason' in r && r.reason ? `${r.state}: ${r.reason}` : r.state;
        const shown = progressShown(r);
        const bar = hIn(doc, 'progress');
        bar.max = 1;
        if (shown.value !== null) bar.value = shown.value;
        bar.title = shown.title;
        const pct = hIn(doc, 'span');
        pct.className = 'ed-task-pct';
        pct.textContent = shown.text;
        row.append(
          label,
          state,
          bar,
          pct,
          enabled(btn('↑', () => this.run({ cmd: 'move-task', id: r.id, index: i - 1 }), named(`Move task ${r.id} up`), this.doc), i > 0),
          enabled(btn('↓', () => this.run({ cmd: 'move-task', id: r.id, index: i + 1 }), named(`Move task ${r.id} down`), this.doc), i < this.rows.length - 1),
          btn('✕', () => this.run({ cmd: 'remove-task', id: r.id }), named(`Remove task ${r.id}`), this.doc),
        );
        return row;
      }),
    );
  }

  say(text: string, error: boolean): void {
    this.status.textContent = text;
    this.status.dataset.error = String(error);
  }
}

function enabled(b: HTMLButtonElement, on: boolean): HTMLButtonElement {
  b.disabled = !on;
  return b;
}

/** How a row's progress reads. A running task at 0 has reported nothing yet, and an exploration
 * reports nothing until the room is done: an indeterminate bar says "working" where 0 % reads as stuck. */
export function progressShown(r: Pick<TaskRow, 'state' | 'progress'>): { value: number | null; text: string; title: string } {
  if (r.state === 'Running' && r.progress === 0) return { value: null, text: '…', title: 'Running; this task has not said how far it is' };
  const pct = Math.round(Math.min(1, Math.max(0, r.progress)) * 100);
  return { value: r.progress, text: `${pct}%`, title: `${pct} %` };
}
