// The Task Editor's Save tasks / Load tasks: the queue still to run and the nav points to a JSON file
// (task-file.ts), and back. Loading checks the whole file first; only then are the nav points put in
// the viewport and the tasks queued (not started). Tasks live in the robot's Core, so a file with
// tasks needs a connection.
import { hIn } from '../dom';
import { download, fileStem } from '../download';
import { parseTaskFile, taskFileText, type TaskCheck, type TaskParams } from './task-file';

export interface TaskFileHost {
  /** The tasks waiting or running, queued from this page, in order. */
  pending(): { name: string; params: Record<string, unknown> }[];
  navPoints(): [number, number][];
  setNavPoints(points: [number, number][]): void;
  addTask(name: string, params: TaskParams, start: boolean): Promise<number | null>;
  connected(): boolean;
  check: TaskCheck;
  say(text: string, error: boolean): void;
}

export class TaskFileControl {
  readonly root: HTMLElement;
  private readonly input: HTMLInputElement;

  constructor(private readonly doc: Document, private readonly host: TaskFileHost) {
    this.input = hIn(doc, 'input', { type: 'file', accept: '.json,application/json', id: 'task-file-input', 'aria-label': 'Task file to load', hidden: '' });
    this.input.addEventListener('change', () => {
      const f = this.input.files?.[0];
      this.input.value = '';
      if (f) void f.text().then((t) => this.load(f.name, t));
    });
    const save = hIn(doc, 'button', { type: 'button', id: 'tasks-save', title: 'Save the queue and the nav points as a JSON file' }, 'Save tasks…');
    save.addEventListener('click', () => this.save());
    const load = hIn(doc, 'button', { type: 'button', id: 'tasks-load', title: 'Load a queue and nav points from a JSON file' }, 'Load tasks…');
    load.addEventListener('click', () => this.input.click());
    this.root = hIn(doc, 'div', { class: 'row' }, save, load, this.input);
  }

  save(): void {
    const tasks = this.host.pending();
    const nav = this.host.navPoints();
    const name = `${fileStem('tasks')}.json`;
    download(this.doc, name, taskFileText(tasks, nav), 'application/json');
    this.host.say(`Saved ${tasks.length} task${tasks.length === 1 ? '' : 's'} and ${nav.length} nav point${nav.length === 1 ? '' : 's'} to ${name}.`, false);
  }

  async load(name: string, text: string): Promise<void> {
    let file;
    try {
      file = parseTaskFile(text, this.host.check);
    } catch (e) {
      return this.host.say(`${name}: ${(e as Error).message}. Nothing was loaded.`, true);
    }
    if (file.tasks.length && !this.host.connected()) {
      return this.host.say(`${name}: ${file.tasks.length} task(s) need a connected robot (the queue is the robot's Core): Connect, then load again. Nothing was loaded.`, true);
    }
    this.host.setNavPoints(file.nav_points_mm);
    let queued = 0;
    for (const t of file.tasks) {
      if ((await this.host.addTask(t.name, t.params, false)) !== null) queued++;
      else return this.host.say(`${name}: queued ${queued} of ${file.tasks.length} tasks; ${t.name} was refused by the Core (see above).`, true);
    }
    this.host.say(`${name}: loaded ${file.nav_points_mm.length} nav point(s) and queued ${queued} task(s) (press Start queue to run them).`, false);
  }
}
