// Wires the Task Editor, the Settings Editor and the viewport tools to the Interface page: the core's
// validation and curve preview run on this thread (the WASM free functions), task and live-setting
// commands go to the Core in the worker. The page creates one `Editors` and calls a few hooks.
import { loadCore, type Wasm } from '../../core/load';
import { navPreview, taskCheck, taskSpecs } from '../../core/tasks';
import type { CoreSnapshot, Pose } from '../../core/types';
import { poseText } from '../interface/viewport/home-base';
import type { FromCoreEditor, TaskRow, ToCoreEditor } from '../../runtime/editor-messages';
import { EditorClient } from './editor-client';
import { SettingsEditor } from './settings-editor';
import { SettingsStore, message } from './settings-store';
import { TaskEditor } from './task-editor';
import { TaskFileControl } from './task-file-control';
import { EditorViewportTools, type NavCurve } from './viewport-tools';
import { hIn } from '../dom';

export interface EditorsHost {
  sendEditor(m: ToCoreEditor): void;
  onEditorReply: ((m: FromCoreEditor) => void) | null;
  readonly link: string;
  readonly snapshot: CoreSnapshot | null;
  readonly plan: { rgba: Uint8Array; width_px: number; height_px: number; mm_per_px: number } | null;
  /** An emulator is running: the Place Home Base tool moves its base too. */
  readonly emulating: boolean;
  placeEmulatorBase(pose: Pose | null): Promise<{ ok: boolean; error?: string }>;
}

/** The setting the Place Home Base tool sets: where the base is in the robot's frame. */
export const HOME_BASE_KEY = 'home_base.pose';

export class Editors {
  readonly root: HTMLElement;
  readonly tools: EditorViewportTools;
  /** Settles once the settings are loaded (or loading failed): the page connects after it. */
  readonly ready: Promise<void>;
  store: SettingsStore | null = null;
  taskEditor: TaskEditor | null = null;
  settingsEditor: SettingsEditor | null = null;
  private wasm: Wasm | null = null;
  private readonly client: EditorClient;

  constructor(private readonly doc: Document, private readonly host: EditorsHost, private readonly log: (level: 'info' | 'warning' | 'error', msg: string) => void) {
    this.root = hIn(doc, 'div');
    this.root.className = 'ed-root';
    this.root.textContent = 'Loading the task and settings editors…';
    this.client = new EditorClient(host);
    this.tools = new EditorViewportTools({
      preview: (points) => this.preview(points),
      queueStraightPath: (x, y) => void this.taskEditor?.addTask('straight-path', { x_mm: x, y_mm: y }, true),
      heatAt: async (x, y) => {
        if (!this.connected()) return null;
        return this.client.request<{ open: number; collision: number }>({ cmd: 'env-info', x_mm: x, y_mm: y }).catch(() => null);
      },
      plan: () => host.plan,
      robot: () => host.snapshot?.pose ?? null,
      placeHomeBase: (pose) => this.placeHomeBase(pose),
      removeHomeBase: () => this.placeHomeBase(null),
    });
    this.ready = this.init().catch((e: unknown) => {
      this.root.textContent = `The editors could not load the core: ${message(e)}`;
    });
    // The e2e tests' handle on the editors: never in a production build.
    const view = doc.defaultView;
    if (view && (import.meta.env.DEV || import.meta.env.MODE === 'test')) view.__emssEditors = this.debugHook();
  }

  /** The user's overrides for the Core's constructor (CoreSettings.settings). */
  coreSettings(): Record<string, unknown> {
    return this.store?.overridesCopy() ?? {};
  }

  /** Once per displayed frame. */
  frame(nowMs: number): void {
    this.taskEditor?.frame(nowMs);
  }

  private connected(): boolean {
    return this.host.link === 'connected' || this.host.link === 'connecting';
  }

  private async init(): Promise<void> {
    const wasm = await loadCore();
    this.wasm = wasm;
    let storage: Storage | null = null;
    try {
      storage = this.doc.defaultView?.localStorage ?? null;
    } catch {
      storage = null; // storage disabled: settings still work for this session
    }
    const store = new SettingsStore(wasm, storage);
    this.store = store;
    for (const n of store.loadNotes) this.log('warning', n);
    store.onChange((changed) => void this.applyLive(changed));
    const specs = taskSpecs(wasm);
    this.taskEditor = new TaskEditor(this.doc, {
      client: this.client,
      specs,
      settingValue: (k) => store.value(k),
      navPoints: () => this.tools.nav.points,
      connected: () => this.connected(),
    });
    const taskEditor = this.taskEditor;
    const nav = this.tools.nav;
    taskEditor.root.append(new TaskFileControl(this.doc, {
      pending: () => taskEditor.pending(),
      navPoints: () => nav.points.map(([x, y]) => [x, y]),
      setNavPoints: (points) => (nav.clear(), points.forEach(([x, y]) => nav.add(x, y))),
      addTask: (name, params, start) => taskEditor.addTask(name, params, start),
      connected: () => this.connected(),
      check: (name, params) => taskCheck(wasm, name, params),
      say: (text, error) => taskEditor.say(text, error),
    }).root);
    this.settingsEditor = new SettingsEditor(this.doc, store);
    this.root.replaceChildren(this.taskEditor.root, this.settingsEditor.root);
  }

  /** A changed setting reaches the running core at once; the core re-checks it. */
  private async applyLive(changed: Record<string, unknown>): Promise<void> {
    if (!this.connected()) return;
    try {
      await this.client.request({ cmd: 'import-settings', json: JSON.stringify(changed) });
    } catch (e) {
      this.log('error', `The running core refused the settings: ${message(e)}`);
    }
  }

  /**
   * The Place Home Base tool: (a) with the emulator, its base moves (the emulator checks the spot first,
   * so a refused spot changes nothing), and (b) the Core's `home_base.pose` is set to the same numbers.
   * The viewport shows the floor in the Core's frame, which is the emulator's floor frame from the
   * start (the Core starts at the emulator's start pose), so one click means the same spot to both.
   * With a real Create only (b). `null` takes the base away and clears the setting.
   */
  async placeHomeBase(pose: Pose | null): Promise<string> {
    const store = this.store;
    if (!store) return 'The settings are not loaded, so the Home Base cannot be set.';
    const where = pose ? `x ${pose.x_mm} mm, y ${pose.y_mm} mm, beams at ${pose.heading_deg}°` : '';
    let moved = '';
    if (this.host.emulating) {
      const r = await this.host.placeEmulatorBase(pose);
      if (!r.ok) {
        const text = `The Home Base was not ${pose ? 'placed' : 'removed'}: ${r.error ?? 'the emulator refused it'}`;
        this.log('warning', text);
        return text;
      }
      moved = pose ? "the emulator's base is there" : "the emulator's base is gone";
    }
    const result = await Promise.resolve(store.request(HOME_BASE_KEY, pose ? poseText(pose) : ''));
    if (!result.ok) {
      const text = `${HOME_BASE_KEY} was not set: ${result.error}${moved ? ` (${moved})` : ''}`;
      this.log('warning', text);
      return text;
    }
    const text = pose
      ? `Home Base at ${where}: ${moved ? `${moved}, and ` : ''}${HOME_BASE_KEY} = ${poseText(pose)} tells the robot.`
      : `Home Base removed: ${moved ? `${moved}, and ` : ''}${HOME_BASE_KEY} is cleared.`;
    this.log('info', text);
    return text;
  }

  /** The Core's "Dock now" (a running mission goes home, else a dock task starts); rejects with the Core's message. */
  dockNow(): Promise<unknown> {
    return this.client.request({ cmd: 'dock-now' });
  }

  private preview(points: [number, number][]): NavCurve {
    if (!this.wasm) throw new Error('the core is still loading');
    const pose = this.host.snapshot?.pose ?? null;
    return navPreview(this.wasm, points, pose, this.coreSettings());
  }

  /** What the e2e tests read (development builds and tests only). */
  debugHook() {
    return {
      navPoints: () => this.tools.nav.points.map((p) => [...p]),
      curve: () => this.tools.currentCurve(),
      tasks: (): TaskRow[] => this.taskEditor?.rows ?? [],
      settings: () => this.store?.overridesCopy() ?? null,
      ready: () => this.ready.then(() => !!this.store),
      addTask: (name: string, params: Record<string, unknown>, start: boolean) => this.taskEditor?.addTask(name, params, start) ?? Promise.resolve(null),
      setting: (key: string) => this.store?.value(key) ?? null,
    };
  }
}

declare global {
  interface Window {
    /** The editors' test handle: present in development builds and tests, never in production. */
    __emssEditors?: ReturnType<Editors['debugHook']>;
  }
}
