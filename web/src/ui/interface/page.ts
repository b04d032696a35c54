// The emss Interface (report 5.4.1): Connection, Controller and Data groups around one or more viewports.
// The core runs in a worker (see session.ts); this page only turns user actions into messages and draws
// the latest snapshot at display rate.
import type { ControllerKind, CoreSettings, TrackerKind } from '../../core/types';
import type { LinkState } from '../../runtime/messages';
import { MESSAGES } from '../../transport/messages';
import { TransportError } from '../../transport/transport';
import { requestCreatePort, serialOf, type SerialPortLike } from '../../transport/webserial';
import { btn, copyStyleSheets, h, labelled, numberInput, select } from '../dom';
import { Driver } from './drive/driver';
import { JoystickWidget } from './drive/joystick';
import { bundledMaps, loadBundled, loadOwn, type BundledMap, type FloorPlan } from './maps';
import { HistoryPanel } from './panels/history';
import { SensorsPanel } from './panels/sensors';
import { PlotPanel } from './plots/plot-panel';
import { BatteryPanel } from './panels/battery';
import { PACK_CAPACITY_MAH, startingChargeMah } from './panels/battery-text';
import { poseText } from './viewport/home-base';
import { SerialPanel } from './panels/serial';
import { Session } from './session';
import { positionCov, type Scene } from './viewport/layers';
import { Viewport } from './viewport/viewport';
import type { PageHandle } from '../../app/routes';
import { Editors } from '../editors/editors';
import { PAGE_KEYS, PageSettings } from './page-settings';
import { RobotChoice } from './robot-choice';
import { confirmDialog } from './confirm-dialog';
import { checkPngBlob, MAP_LIMITS } from './map-limits';
import { FULL_MODE_WARNING, safetiesOff, warnOf } from './safety-settings';
import { describeSession, idbStore, loadSession, SAVED_LOG_LINES, SAVE_INTERVAL_MS, SessionSaver, type SavedMap, type SavedMaps, type SavedSession, type SavedTask } from './saved-session';
import type { Pose } from '../../core/types';
import { VIEW_FEED_CHANNEL } from '../../runtime/view-feed';
import { ViewFeedClient } from './viewport/view-feed-client';
import { CameraPanel } from './camera/camera-panel';
import { DATA_PX, MAX_VIEWPORTS, SIDE_PX, clearLayout, defaultLayout, loadLayout, saveLayout, splitHandle, type InterfaceLayout } from './layout';
import { FirstVisit, ShortcutHelp } from './first-visit';
import { FloorPlanImport } from './map-import-control';
import { MapExport } from './map-export';
import { RecordingPanel } from './recording/panel';
import { CAMERA_EVERY_MS, CAMERA_MAX_PX } from '../../recording/format';

const DEFAULT_ROOM_MM = 10_000;
/** The page's own setting (not the Core's): the emulator's starting charge, kept across reloads. */
const START_CHARGE_STORAGE_KEY = 'emss.emulator.start_charge.v1';
const HOME_BASE_KEY = 'home_base.pose';
const WARN_PERCENT_KEY = 'battery.warn_percent';

/** The shell's page entry (app/routes.ts). The page stays mounted while hidden: the robot keeps its link. */
export function mount(host: HTMLElement): PageHandle {
  host.replaceChildren();
  new InterfacePage(host);
  return {};
}

class InterfacePage {
  private readonly session: Session;
  private readonly history = new HistoryPanel(document);
  private readonly serialPanel = new SerialPanel(document);
  private readonly sensors = new SensorsPanel(document);
  private readonly plots = new PlotPanel(document);
  private readonly joystick = new JoystickWidget(document);
  private readonly battery: BatteryPanel;
  /** Record / replay (ui/interface/recording/). */
  private readonly recording: RecordingPanel<FloorPlan>;
  /** The Home Base the user left on each map (placed, moved or removed), for the next emulator start. */
  private readonly basesByMap = new Map<string, Pose | null>();
  private readonly driver: Driver;
  private readonly editors: Editors;
  /** The page's controls that are core settings; set once the settings are loaded. */
  private pageSettings: PageSettings | null = null;
  /** Settles once the setting controls are bound (or the settings could not load). */
  private readonly bound: Promise<void>;
  private readonly viewports: Viewport[] = [];
  private readonly popouts = new Set<Window>();
  private maps: BundledMap[] = [];
  private wakeLock: WakeLockLike | null = null;
  private raf = 0;
  private tab: 'history' | 'serial' | 'sensors' | 'plots' = 'history';
  private estopActive = false;
  private disposed = false;
  /** The browser benchmark draws viewports itself, timed, without the animation frame competing. */
  private drawingPaused = false;

  // controls
  private readonly transportSel = select([['emulator', 'Emulator'], ['serial', 'Create (WebSerial)']], 'Transport');
  private readonly mapSel = select([], 'Map');
  private readonly ownFile = h('input', { type: 'file', accept: 'image/png', 'aria-label': 'Own map PNG' });
  private readonly ownScale = numberInput(50, 1, 1000, 1, 'Own map mm per pixel');
  // The controls below that are settings start empty and disabled: `bindSettings` shows the user's
  // settings in them once loaded (the schema in core-rs/engine/src/config.rs holds the defaults).
  private readonly noiseBox = h('input', { type: 'checkbox', 'aria-label': 'Odometry noise', disabled: '' });
  private readonly seedInput = settingInput(1, 'Emulator noise seed');
  private readonly chargeInput = h('input', { type: 'number', id: 'emulator-charge', min: '0', max: String(PACK_CAPACITY_MAH), step: '10', 'aria-label': 'Emulator starting charge' });
  private readonly chargeUnit = Object.assign(select([['mAh', 'mAh'], ['%', '%']], 'Emulator starting charge unit'), { id: 'emulator-charge-unit' });
  private readonly portSel = select([['new', 'Choose a port…']], 'Serial port');
  private readonly controllerSel = select([['emss', 'Emss Controller'], ['fluid', 'Fluid Drive'], ['block', 'Block Drive']], 'Controller');
  private readonly trackerSel = select([['arc', 'Arc (exact)'], ['raw', 'Raw (report)']], 'Movement tracker');
  private readonly fullBox = h('input', { type: 'checkbox', 'aria-label': 'Full mode' });
  /** Which robot (issue 15): the port's baud, the Core's model, the emulated robot. */
  private readonly robot = new RobotChoice();
  private readonly connectBtn = btn('Connect', () => void this.connect(), { id: 'connect' });
  /** The connect in progress (connect() queues behind it). */
  private connecting: Promise<void> = Promise.resolve();
  private readonly disconnectBtn = btn('Disconnect', () => this.disconnect(), { id: 'disconnect' });
  private readonly status = h('div', { class: 'status', role: 'status', id: 'link-status', 'data-state': 'idle' }, 'Not connected.');
  private readonly banner = h('div', { class: 'banner', role: 'alert', id: 'safety-banner' });
  /** Up while any safety is off (safety-settings.ts), naming each. */
  private readonly safetyOffBanner = h('div', { class: 'banner safety-off', role: 'alert', id: 'safety-off-banner', hidden: '' });
  private readonly ownStatus = h('div', { class: 'status', id: 'own-map-status', role: 'status' });
  /** Floor plans from files (map_server YAML + image, or PNG) and the maps' export (map-import*.ts, map-export.ts). */
  private readonly planImport = new FloorPlanImport({
    pngScale: () => Number(this.ownScale.value),
    log: (level, message) => this.log(level, message),
    currentMapName: () => this.session.plan?.name ?? this.mapSel.value,
    imported: () => (this.ownFile.value = ''),
  });
  private readonly mapExport = new MapExport({
    mapsBlob: async () => (await this.session.refreshMaps(), this.session.maps?.blob ?? null),
    heatColors: () => ({ open: String(this.editors.store?.value('heat_map.open_area_color') ?? '#00c000'), collision: String(this.editors.store?.value('heat_map.collision_area_color') ?? '#e00000') }),
    log: (level, message) => this.log(level, message),
  });
  private readonly restoreOffer = h('div', { class: 'restore-offer', id: 'restore-offer', role: 'alertdialog', hidden: '' });
  /** The session saved to IndexedDB as it goes (saved-session.ts); null without IndexedDB. */
  private saver: SessionSaver | null = null;
  /** Saving waits until the user answered the restore offer (or there was none). */
  private saving = false;
  private currentMap: SavedMap | null = null;
  /** A restored session's pose and queue, used by the next connect. */
  private pendingStart: Pose | null = null;
  private pendingTasks: SavedTask[] = [];
  /** A restored session's heat and robot maps, imported by the Core of the next connect. */
  private pendingMaps: SavedMaps | null = null;
  private readonly estopBtn = btn('E-STOP', () => this.emergencyStop(), { class: 'estop', id: 'estop', title: 'Emergency stop (Space or Escape)' });
  private readonly releaseBtn = btn('Release E-STOP / resume', () => this.release(), { id: 'release-estop' });
  private readonly exclusiveBox = h('input', { type: 'checkbox', 'aria-label': 'Exclusive yokes' });
  private readonly accel = settingInput(0.5, 'Acceleration (yoke per second, 0 = none)');
  private readonly decel = settingInput(0.5, 'Deceleration (yoke per second, 0 = none)');
  private readonly blockDist = settingInput(10, 'Block distance mm');
  private readonly blockAngle = settingInput(1, 'Block angle deg');
  private readonly blockSpeed = settingInput(10, 'Block speed mm/s');
  private readonly blockTurnSpeed = settingInput(5, 'Block turn speed deg/s');
  private readonly readout = h('div', { class: 'row', id: 'readout' });
  private readonly views = h('div', { class: 'views' });
  private readonly panelBox: HTMLElement;
  private readonly camera: CameraPanel;
  /** The layout as restored and as the user changes it (layout.ts); saved on every change. */
  private layoutState: InterfaceLayout = loadLayout(storage());
  private restoringLayout = false;
  /** The page's own drawn frames (the e2e test checks they stop while the window is hidden). */
  private pageFrames = 0;
  private readonly presentBtn = btn('Present', () => this.openPresent(), { id: 'open-present', title: 'Open the Present view in its own tab: view only, made for sharing on a call' });

  constructor(private readonly root: HTMLElement) {
    this.session = new Session({
      link: (s, kind, msg) => this.onLink(s, kind, msg),
      frame: (snap, serial, _stats) => {
        const now = performance.now();
        this.serialPanel.add(serial, now);
        if (snap) {
          this.history.add(snap.log ?? []);
          this.sensors.add(snap.sensors ?? {});
          this.plots.add(snap);
        }
      },
      notice: (level, message) => this.log(level, message),
      stalled: (ms) => this.setBanner(`The core worker has not answered for ${(ms / 1000).toFixed(1)} s.`),
    });
    this.driver = new Driver(window, this.joystick, {
      yokes: (y) => this.session.send({ type: 'joystick', x: y.x, y: y.y }),
      emergencyStop: () => this.emergencyStop(),
    });
    this.editors = new Editors(document, this.session, (level, msg) => this.log(level, msg));
    this.recording = new RecordingPanel({
      session: this.session,
      plan: async (name) => {
        const m = this.maps.find((b) => b.name === name);
        return m ? loadBundled(m).catch(() => null) : null;
      },
      mapName: () => (this.transportSel.value === 'emulator' && !this.ownFile.files?.length ? this.mapSel.value || null : null),
      log: (level, msg) => this.log(level, msg),
    });
    this.battery = new BatteryPanel(document, {
      warnPercent: () => {
        const v = this.editors.store?.value(WARN_PERCENT_KEY);
        return typeof v === 'number' ? v : NaN;
      },
      dockNow: () => this.editors.dockNow(),
      connected: () => this.session.link === 'connected',
      log: (level, msg) => this.log(level, msg),
    });
    this.panelBox = h('div', { class: 'data' });
    this.camera = new CameraPanel({ pose: () => this.session.snapshot?.pose ?? null, log: (level, msg) => this.log(level, msg) });
    // While a recording is written and the camera runs, a still goes into it every CAMERA_EVERY_MS.
    setInterval(() => {
      if (!this.recording.writing) return;
      void this.camera.grabJpeg(CAMERA_MAX_PX).then((jpeg) => jpeg && this.recording.writing && this.session.recordCamera(jpeg));
    }, CAMERA_EVERY_MS);
    this.layout();
    this.restoreLayout();
    this.bound = this.bindSettings();
    void this.init();
    this.raf = requestAnimationFrame((t) => this.frame(t));
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'visible') void this.updateWakeLock(this.session.link === 'connected');
    });
    this.guardPageLifecycle();
    // The e2e tests' and the browser benchmark's handle on the page: never in a production build.
    if (import.meta.env.DEV || import.meta.env.MODE === 'test') window.__emss = this.debugHook();
  }

  /**
   * A Create obeys its last command until told otherwise, so leaving the page must stop it: a
   * best-effort stop on pagehide (close, reload, navigation) and freeze (a discarded or sleeping tab),
   * and a "leave the page?" prompt while the robot is connected and moving. The Create's power button
   * stays the last line (README).
   */
  private guardPageLifecycle(): void {
    const stop = (): void => {
      if (this.session.link === 'connected' || this.session.link === 'connecting') this.session.send({ type: 'estop' });
    };
    window.addEventListener('pagehide', () => {
      stop();
      void this.saver?.flush(); // the session as it was at the last moment
    });
    document.addEventListener('freeze', () => {
      stop();
      void this.saver?.flush();
    });
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'hidden') void this.saver?.flush(); // a tab put away may never come back
    });
    window.addEventListener('beforeunload', (e) => {
      if (!this.robotMoving()) return;
      e.preventDefault();
      e.returnValue = ''; // older Chromium needs it to show the prompt
    });
  }

  /** Connected, and the wheels are commanded to turn or a task is running. */
  private robotMoving(): boolean {
    const s = this.session.snapshot;
    if (this.session.link !== 'connected' || !s) return false;
    return s.task_running === true || Math.abs(s.wheels.left_mm_s) > 0 || Math.abs(s.wheels.right_mm_s) > 0;
  }

  dispose(): void {
    this.disposed = true;
    cancelAnimationFrame(this.raf);
    this.session.disconnect();
    for (const w of this.popouts) w.close();
    void this.wakeLock?.release().catch(() => undefined);
  }

  // ── layout ───────────────────────────────────────────────────────────────
  private layout(): void {
    this.fullBox.addEventListener('change', () => {
      this.updateSafetyBanner();
      if (!this.fullBox.checked) return;
      void confirmDialog(document, { title: 'Turn Full mode on?', message: FULL_MODE_WARNING, confirmLabel: 'Use Full mode' }).then((ok) => {
        if (!ok) this.fullBox.checked = false;
        this.updateSafetyBanner();
      });
    });
    this.ownFile.addEventListener('change', () => (this.planImport.clear(), void this.checkOwnFile()));
    this.loadStartCharge();
    const saveCharge = (): void => this.saveStartCharge();
    this.chargeInput.addEventListener('change', saveCharge);
    this.chargeUnit.addEventListener('change', () => {
      // The same charge in the other unit, so switching the unit does not change what the robot gets.
      const v = Number(this.chargeInput.value);
      if (Number.isFinite(v) && this.chargeInput.value !== '') {
        this.chargeInput.value = String(this.chargeUnit.value === '%' ? Math.round((v / PACK_CAPACITY_MAH) * 1000) / 10 : Math.round((v / 100) * PACK_CAPACITY_MAH));
      }
      this.chargeInput.max = this.chargeUnit.value === '%' ? '100' : String(PACK_CAPACITY_MAH);
      this.chargeInput.step = this.chargeUnit.value === '%' ? '1' : '10';
      saveCharge();
    });
    this.ownScale.min = String(MAP_LIMITS.mm_per_px_min);
    this.ownScale.max = String(MAP_LIMITS.mm_per_px_max);
    this.exclusiveBox.addEventListener('change', () => (this.joystick.exclusive = this.exclusiveBox.checked));
    this.transportSel.addEventListener('change', () => this.showTransportOptions());
    this.controllerSel.addEventListener('change', () => this.showControllerPanels());

    const emuOpts = h('div', { id: 'emulator-options' },
      h('div', { class: 'row' }, labelled('Map ', this.mapSel)),
      h('div', { class: 'row' }, labelled('Own PNG ', this.ownFile)),
      this.ownStatus,
      h('div', { class: 'row' }, labelled('Scale ', this.ownScale), 'mm/px'),
      this.planImport.root,
      h('div', { class: 'row' }, labelled('', this.noiseBox), 'odometry noise', labelled(', seed ', this.seedInput)),
      h('div', { class: 'row', title: `The emulated battery's charge when the emulator starts: 0–${PACK_CAPACITY_MAH} mAh, or 0–100 % of the ${PACK_CAPACITY_MAH} mAh pack` },
        labelled('Battery at start ', this.chargeInput), this.chargeUnit),
    );
    const serialOpts = h('div', { id: 'serial-options', hidden: '' },
      h('div', { class: 'row' }, labelled('Port ', this.portSel)),
      this.robot.baudLine,
    );
    const connection = h('fieldset', {}, h('legend', {}, 'Connection'),
      h('div', { class: 'row' }, labelled('Transport ', this.transportSel)),
      this.robot.row,
      emuOpts, serialOpts,
      h('div', { class: 'row' }, labelled('Controller ', this.controllerSel)),
      h('div', { class: 'row' }, labelled('Tracker ', this.trackerSel)),
      h('div', { class: 'row' }, labelled('', this.fullBox), 'Full mode (no cliff/wheel-drop safety)'),
      h('div', { class: 'row' }, this.connectBtn, this.disconnectBtn),
      this.status,
    );
    const block = h('div', { class: 'block-drive', id: 'block-drive' },
      h('div', { class: 'row' }, h('strong', {}, 'Block Drive')),
      h('div', { class: 'row' }, labelled('Distance ', this.blockDist), 'mm', labelled(' at ', this.blockSpeed), 'mm/s'),
      h('div', { class: 'row' }, labelled('Angle ', this.blockAngle), '°', labelled(' at ', this.blockTurnSpeed), '°/s'),
      h('div', { class: 'row' },
        btn('▲ Forward', () => this.block('move', +1), { id: 'block-forward' }),
        btn('▼ Back', () => this.block('move', -1), { id: 'block-back' }),
        btn('⟲ Left', () => this.block('turn', +1), { id: 'block-left' }),
        btn('⟳ Right', () => this.block('turn', -1), { id: 'block-right' }),
      ),
    );
    const controller = h('fieldset', {}, h('legend', {}, 'Controller'),
      this.safetyOffBanner,
      this.battery.banner,
      this.estopBtn,
      h('div', { class: 'row' }, this.releaseBtn),
      this.banner,
      h('div', { id: 'fluid-drive' },
        this.joystick.root,
        h('div', { class: 'row' }, labelled('', this.exclusiveBox), 'exclusive yokes'),
        h('div', { class: 'row' }, labelled('Accel ', this.accel), labelled('Decel ', this.decel), '/s'),
        h('div', { class: 'row' }, 'Keys: arrows/WASD drive, Space/Esc E-STOP. Gamepad: left stick, button B E-STOP.'),
      ),
      block,
      this.readout,
    );
    const side = h('div', { class: 'side' }, h('h2', { style: 'margin:0 0 6px;font-size:16px' }, 'emss Interface'), this.restoreOffer, connection, this.recording.root, controller, this.battery.root, this.mapExport.root,
      h('div', { class: 'row' }, btn('Add viewport', () => this.addViewportSaved(), { id: 'add-viewport' }), this.presentBtn,
        btn('Reset layout', () => this.resetLayout(), { id: 'reset-layout', title: 'One viewport with every layer, the History panel, the default splits' })),
      this.camera.root, this.editors.root);
    const tabs = h('div', { class: 'tabs', role: 'tablist' });
    const panels = { history: this.history.root, serial: this.serialPanel.root, sensors: this.sensors.root, plots: this.plots.root };
    for (const [key, label] of [['history', 'History'], ['serial', 'Serial Port'], ['sensors', 'Sensors'], ['plots', 'Plots']] as const) {
      const b = btn(label, () => {
        this.tab = key;
        for (const [k, p] of Object.entries(panels)) p.hidden = k !== key;
        for (const t of tabs.children) t.setAttribute('aria-selected', String(t === b));
        this.layoutChanged();
      }, { role: 'tab', 'aria-selected': String(key === 'history'), id: `tab-${key}` });
      tabs.append(b);
    }
    this.serialPanel.root.hidden = true;
    this.sensors.root.hidden = true;
    this.plots.root.hidden = true;
    this.panelBox.append(tabs, this.history.root, this.serialPanel.root, this.sensors.root, this.plots.root);
    const shell = h('div', { class: 'emss-if' }, side, this.views, this.panelBox);
    this.root.append(shell);
    this.layoutShell(shell);
    this.planImport.acceptDrops(this.views);
    this.mapExport.contextMenuOn(this.views);
    this.showTransportOptions();
    this.showControllerPanels();
    this.setConnected(false);
  }

  /** The report's Controller tabs: Block Drive moves by steps, Fluid Drive by yokes, Emss does both. */
  private showControllerPanels(): void {
    const c = this.controllerSel.value;
    document.getElementById('fluid-drive')!.hidden = c === 'block';
    document.getElementById('block-drive')!.hidden = c === 'fluid';
  }

  private showTransportOptions(): void {
    const serial = this.transportSel.value === 'serial';
    document.getElementById('emulator-options')!.hidden = serial;
    document.getElementById('serial-options')!.hidden = !serial;
    if (serial) void this.refreshPorts();
  }

  /** The page's setting controls show the user's settings and save changes (page-settings.ts). */
  private async bindSettings(): Promise<void> {
    await this.editors.ready;
    const store = this.editors.store;
    if (!store) return; // the editors say why the core could not load
    const ps = new PageSettings(store, (msg) => this.log('warning', msg));
    const ramp = (): void => {
      this.driver.settings = { accel_per_s: ps.number(PAGE_KEYS.accel), decel_per_s: ps.number(PAGE_KEYS.decel) };
    };
    ps.bind(this.controllerSel, PAGE_KEYS.controller, () => this.showControllerPanels());
    ps.bind(this.trackerSel, PAGE_KEYS.tracker);
    ps.bind(this.noiseBox, PAGE_KEYS.noise);
    ps.bind(this.seedInput, PAGE_KEYS.seed);
    ps.bind(this.accel, PAGE_KEYS.accel, ramp);
    ps.bind(this.decel, PAGE_KEYS.decel, ramp);
    ps.bind(this.blockDist, PAGE_KEYS.blockDistance);
    ps.bind(this.blockSpeed, PAGE_KEYS.blockSpeed);
    ps.bind(this.blockAngle, PAGE_KEYS.blockAngle);
    ps.bind(this.blockTurnSpeed, PAGE_KEYS.blockTurnSpeed);
    this.pageSettings = ps;
    store.gate = {
      warn: warnOf,
      confirm: (warning) => confirmDialog(document, { title: 'Turn a safety off?', message: warning, confirmLabel: 'Turn it off' }),
    };
    store.onChange(() => this.updateSafetyBanner());
    this.updateSafetyBanner();
    this.setConnected(this.session.link === 'connected' || this.session.link === 'connecting');
  }

  private async init(): Promise<void> {
    await this.bound;
    const serial = serialOf(navigator) as (ReturnType<typeof serialOf> & EventTarget) | null;
    if (serial && 'addEventListener' in serial) {
      serial.addEventListener('connect', () => void this.refreshPorts());
      serial.addEventListener('disconnect', () => void this.refreshPorts());
    }
    try {
      this.maps = await bundledMaps();
      for (const m of this.maps) this.mapSel.add(new Option(`${m.name} (${m.mm_per_px} mm/px)`, m.name));
    } catch (e) {
      this.log('error', String(e));
    }
    // A saved session is offered back; nothing is saved until the user answered, so the offer stays
    // good while the page meanwhile opens connected as usual.
    const offered = await this.offerSavedSession();
    if (!offered) this.startSaving();
    // Opens connected to the emulator, so the app shows something useful with no robot at hand.
    const params = new URLSearchParams(location.hash.split('?')[1] ?? '');
    if (params.get('autoconnect') !== '0' && this.maps.length && !this.recording.replayWanted) {
      const want = params.get('map');
      if (want && this.maps.some((m) => m.name === want)) this.mapSel.value = want;
      await this.connect();
    }
  }

  // ── the saved session (saved-session.ts) ───────────────────────────────────
  /** Shows "Restore the session of …?" when one was saved; true when it did. */
  private async offerSavedSession(): Promise<boolean> {
    let idb: IDBFactory | undefined;
    try {
      idb = globalThis.indexedDB;
    } catch {
      idb = undefined;
    }
    if (!idb) {
      this.log('warning', 'This browser has no IndexedDB: the session is not saved across reloads.');
      return false;
    }
    const store = idbStore(idb);
    this.saver = new SessionSaver(store, () => this.collectSession(), (msg) => this.log('warning', msg), SAVE_INTERVAL_MS, () =>
      this.saving ? this.session.refreshMaps() : Promise.resolve(),
    );
    // A browser whose IndexedDB never answers must not hold the page up.
    const timeout = new Promise<{ session: null; note: string }>((resolve) =>
      setTimeout(() => resolve({ session: null, note: 'IndexedDB did not answer within 3 s: no saved session is offered.' }), 3000),
    );
    const { session, note } = await Promise.race([loadSession(store), timeout]);
    if (note) this.log('warning', note);
    if (!session) return false;
    const text = h('span', { id: 'restore-offer-text' }, describeSession(session));
    const restore = btn('Restore', () => void answer(true), { id: 'restore-session' });
    const discard = btn('Discard', () => void answer(false), { id: 'discard-session' });
    this.restoreOffer.replaceChildren(text, h('div', { class: 'row' }, restore, discard));
    this.restoreOffer.hidden = false;
    const answer = async (yes: boolean): Promise<void> => {
      this.restoreOffer.hidden = true;
      if (yes) {
        await this.connecting; // the page's opening connect (always asked before this click) ends first, then is replaced
        await this.stopForRestore();
        this.restoreSession(session);
        this.startSaving();
        if (session.transport === 'emulator') await this.connect();
        else this.log('info', 'Session restored: press Connect to reach the Create; the core starts at the saved pose.');
      } else {
        await this.saver?.discard();
        this.log('info', 'The saved session was discarded.');
        this.startSaving();
      }
    };
    return true;
  }

  /** The session opened meanwhile ends before the saved one is put back (at most 3 s). */
  private async stopForRestore(): Promise<void> {
    await this.bound;
    const live = (): boolean => this.session.link === 'connected' || this.session.link === 'connecting';
    if (!live()) return;
    this.disconnect();
    for (let i = 0; i < 60 && live(); i++) await new Promise((r) => setTimeout(r, 50));
  }

  private startSaving(): void {
    this.saving = true;
    this.saver?.start();
  }

  /** What is saved; null until there is a session worth keeping (a connect or a queued task). */
  private collectSession(): SavedSession | null {
    if (!this.saving || this.session.replaying || (!this.currentMap && !this.session.snapshot)) return null;
    // A restored session's maps until its Core is connected, then the Core's as last fetched.
    const maps = this.pendingMaps ?? this.session.maps;
    return {
      version: 1,
      saved_wall_ms: Date.now(),
      transport: this.transportSel.value === 'serial' ? 'serial' : 'emulator',
      settings: this.editors.store?.overridesCopy() ?? {},
      map: this.currentMap,
      pose: this.session.snapshot?.pose ?? this.pendingStart ?? null,
      log: this.history.entries.slice(-SAVED_LOG_LINES),
      tasks: this.pendingTasks.length ? [...this.pendingTasks] : this.editors.taskEditor?.pending() ?? [],
      ...(maps ? { maps } : {}),
    };
  }

  /** Settings, transport and map as saved; the pose and the queue wait for the connect. */
  private restoreSession(s: SavedSession): void {
    const store = this.editors.store;
    if (store) {
      store.resetAll();
      const r = store.importJson(JSON.stringify(s.settings));
      if (!r.ok) this.log('warning', `Some saved settings were not restored: ${r.error}`);
    }
    this.transportSel.value = s.transport;
    this.showTransportOptions();
    if (s.map?.kind === 'bundled' && this.maps.some((m) => m.name === s.map!.name)) {
      this.mapSel.value = s.map.name;
      this.ownFile.value = '';
    } else if (s.map?.kind === 'own') {
      const dt = new DataTransfer();
      dt.items.add(new File([s.map.png.slice()], s.map.name, { type: 'image/png' }));
      this.ownFile.files = dt.files;
      this.ownScale.value = String(s.map.mm_per_px);
    }
    this.pendingStart = s.pose;
    this.pendingTasks = s.tasks;
    this.pendingMaps = s.maps ?? null;
    this.history.add([...s.log, { time_ms: performance.now(), wall_ms: Date.now(), level: 'info', source: 'interface', message: `— restored the session of ${new Date(s.saved_wall_ms).toLocaleTimeString()} —` }]);
  }

  /** A picked PNG is checked from its header at once; a refused one is cleared, the map stays as it was. */
  private async checkOwnFile(): Promise<void> {
    const f = this.ownFile.files?.[0];
    this.ownStatus.dataset.error = 'false';
    if (!f) return void (this.ownStatus.textContent = '');
    try {
      const { width_px, height_px } = await checkPngBlob(f.name, f);
      this.ownStatus.textContent = `${f.name}: ${width_px}×${height_px} px; used at the next Connect.`;
    } catch (e) {
      this.ownFile.value = '';
      const keep = this.session.plan?.name ?? this.mapSel.value;
      const msg = `${(e as Error).message} The map stays ${keep}.`;
      this.ownStatus.textContent = msg;
      this.ownStatus.dataset.error = 'true';
      this.log('error', msg);
    }
  }

  private updateSafetyBanner(): void {
    const store = this.editors.store;
    const off = safetiesOff((k) => store?.value(k), this.fullBox.checked || this.session.snapshot?.full_mode === true);
    const text = off.length ? `Safety off: ${off.join(' · ')}.` : '';
    if (this.safetyOffBanner.textContent !== text) this.safetyOffBanner.textContent = text;
    this.safetyOffBanner.hidden = !off.length;
  }

  private async refreshPorts(): Promise<void> {
    const serial = serialOf(navigator);
    if (!serial) return;
    const ports = await serial.getPorts().catch(() => [] as SerialPortLike[]);
    const keep = this.portSel.value;
    this.portSel.replaceChildren(new Option('Choose a port…', 'new'));
    ports.forEach((p, i) => {
      const info = p.getInfo?.() ?? {};
      const id = info.usbVendorId !== undefined ? `USB ${hex4(info.usbVendorId)}:${hex4(info.usbProductId ?? 0)}` : `port ${i + 1}`;
      this.portSel.add(new Option(`Granted before: ${id}`, String(i)));
    });
    // Offer a port granted before (getPorts) rather than the chooser, unless the user picked otherwise.
    const exists = [...this.portSel.options].some((o) => o.value === keep);
    this.portSel.value = keep !== 'new' && exists ? keep : ports.length ? '0' : 'new';
  }

  // ── connection ───────────────────────────────────────────────────────────
  private settings(): CoreSettings {
    const ps = this.pageSettings;
    if (!ps) throw new Error('the core\'s settings are not loaded, so no core can be created');
    return {
      controller: ps.text(PAGE_KEYS.controller) as ControllerKind,
      tracker: ps.text(PAGE_KEYS.tracker) as TrackerKind,
      fullMode: this.fullBox.checked,
      settings: this.editors.coreSettings(),
      model: this.robot.model,
    };
  }

  /**
   * Connects one at a time: the restore offer's Connect and the page's own opening one may both be
   * asked for while the first is still loading its map; the second waits, so the last asked wins.
   */
  private connect(): Promise<void> {
    const next = this.connecting.then(() => this.connectNow());
    this.connecting = next.catch(() => undefined);
    return next;
  }

  private async connectNow(): Promise<void> {
    this.recording.beforeConnect();
    this.setBanner('');
    this.connectBtn.disabled = true;
    this.serialPanel.baud = this.robot.info.baud;
    await this.editors.ready; // the saved settings shape the core that is created
    await this.bound;
    try {
      if (this.transportSel.value === 'serial') await this.connectSerial();
      else await this.connectEmulator();
    } catch (e) {
      const msg = e instanceof TransportError ? e.message : String((e as Error).message ?? e);
      this.onLink('error', e instanceof TransportError ? e.kind : 'failed', msg);
    }
  }

  private async connectSerial(): Promise<void> {
    if (!serialOf(navigator)) throw new TransportError('no-webserial', MESSAGES['no-webserial']);
    let port: SerialPortLike;
    if (this.portSel.value === 'new') {
      port = await requestCreatePort(navigator); // inside the click: the browser shows its chooser
      await this.refreshPorts();
    } else {
      const ports = await serialOf(navigator)!.getPorts();
      port = ports[Number(this.portSel.value)] ?? (await requestCreatePort(navigator));
    }
    const start = this.pendingStart ?? { x_mm: DEFAULT_ROOM_MM / 2, y_mm: DEFAULT_ROOM_MM / 2, heading_deg: 90 };
    this.pendingStart = null;
    this.currentMap = null;
    const maps = this.pendingMaps;
    this.pendingMaps = null;
    this.session.send({ type: 'view-map', map: null });
    this.session.connectSerial(port.getInfo?.() ?? null, this.settings(), start, maps);
  }

  private async connectEmulator(): Promise<void> {
    let plan: FloorPlan;
    let map: SavedMap;
    const own = this.ownFile.files?.[0];
    const imported = this.planImport.pending;
    if (imported) {
      plan = imported.plan;
      map = { kind: 'own', name: imported.plan.name, mm_per_px: plan.mm_per_px, png: imported.png };
    } else if (own) {
      plan = await loadOwn(own, Number(this.ownScale.value), null);
      map = { kind: 'own', name: own.name, mm_per_px: plan.mm_per_px, png: new Uint8Array(await own.arrayBuffer()) };
    } else {
      const m = this.maps.find((x) => x.name === this.mapSel.value) ?? this.maps[0];
      if (!m) throw new Error('no bundled map is available (public/maps/index.json)');
      plan = await loadBundled(m);
      map = { kind: 'bundled', name: m.name };
    }
    if (this.pendingStart) {
      plan = { ...plan, start: this.pendingStart }; // a restored session starts where the robot was
      this.pendingStart = null;
    }
    // Checked before anything starts: a bad value is named, with the range, and nothing connects.
    const charge = startingChargeMah(this.chargeInput.value, this.chargeUnit.value === '%' ? '%' : 'mAh');
    // The base the user left on this map last time, else the map's own.
    const last = this.session.plan;
    if (last) this.basesByMap.set(last.name, this.session.emulatorBase);
    const dock = this.basesByMap.has(plan.name) ? this.basesByMap.get(plan.name)! : plan.dock;
    this.currentMap = map;
    this.log('info', `Emulator on ${plan.name} (${plan.width_px}×${plan.height_px} px at ${plan.mm_per_px} mm/px), battery at ${Math.round(charge)} mAh` +
      (dock ? `, Home Base at x ${dock.x_mm} mm, y ${dock.y_mm} mm, beams at ${dock.heading_deg}°` : ', no Home Base'));
    const ps = this.pageSettings;
    const settings = this.settings();
    // The Core starts at the emulator's start pose, so the two frames agree at the start: a robot not
    // told where its base is (home_base.pose empty) gets the emulator's, for this connect only (the
    // user's setting stays empty; the gauge shows what the Core knows).
    const told = String(this.editors.store?.value(HOME_BASE_KEY) ?? '');
    if (dock && told === '') {
      settings.settings = { ...settings.settings, [HOME_BASE_KEY]: poseText(dock) };
      this.log('info', `${HOME_BASE_KEY} is empty: the robot is told the emulator's Home Base (${poseText(dock)}) for this session.`);
    } else if (dock && told !== poseText(dock)) {
      this.log('warning', `${HOME_BASE_KEY} is ${told}, but the emulator's Home Base is at ${poseText(dock)}: the robot will look for its base where the setting says (place the base again, or clear the setting, to make them agree).`);
    }
    const maps = this.pendingMaps;
    this.pendingMaps = null;
    this.session.send({ type: 'view-map', map: map.kind === 'bundled' ? { kind: 'bundled', name: map.name, file: this.maps.find((m) => m.name === map.name)?.file ?? '', mm_per_px: plan.mm_per_px } : { kind: 'own', name: map.name, mm_per_px: map.mm_per_px, png: map.png } });
    await this.session.connectEmulator(plan, settings, ps!.number(PAGE_KEYS.seed), ps!.bool(PAGE_KEYS.noise), maps, { initial_charge_mah: charge, dock });
  }

  private disconnect(): void {
    this.session.send({ type: 'joystick', x: 0, y: 0 });
    this.session.disconnect();
  }

  private onLink(state: LinkState, _kind: string | undefined, message: string | undefined): void {
    const text: Record<LinkState, string> = {
      idle: 'Not connected.',
      connecting: message ?? 'Connecting…', // "Reconnecting… (attempt n …)" from the core worker
      connected: this.session.replaying
        ? (message ?? 'Replaying.')
        : this.transportSel.value === 'serial'
          ? `Connected (${this.robot.info.label} over WebSerial at ${this.robot.info.baud} baud).`
          : `Connected (emulator): an emulated ${this.robot.info.label}.`,
      disconnected: message ?? MESSAGES.disconnected,
      error: message ?? MESSAGES.failed,
    };
    this.status.textContent = text[state];
    this.status.dataset.state = state;
    if (message) this.log(state === 'error' || state === 'disconnected' ? 'error' : 'info', message);
    else this.log('info', text[state]);
    this.setConnected(state === 'connected' || state === 'connecting');
    this.recording.linkChanged(state);
    void this.updateWakeLock(state === 'connected');
    if (state === 'connected' && this.pendingTasks.length) void this.requeue();
  }

  /** A restored session's tasks, queued again (not started). */
  private async requeue(): Promise<void> {
    const tasks = this.pendingTasks;
    await this.bound;
    for (const t of tasks) await this.editors.taskEditor?.addTask(t.name, t.params, false);
    this.pendingTasks = [];
    this.log('info', `Re-queued ${tasks.length} task${tasks.length === 1 ? '' : 's'} of the restored session (press Start queue to run them).`);
  }

  private setConnected(on: boolean): void {
    this.connectBtn.disabled = on;
    this.disconnectBtn.disabled = !on;
    // Controller and tracker are chosen while disconnected (they shape the core that is created).
    for (const c of [this.transportSel, this.fullBox, this.mapSel, this.ownFile, this.ownScale, this.portSel, this.chargeInput, this.chargeUnit]) {
      c.disabled = on;
    }
    // The settings read at connect; before the settings are loaded they stay disabled.
    for (const c of [this.controllerSel, this.trackerSel, this.noiseBox, this.seedInput]) {
      c.disabled = on || !this.pageSettings;
    }
  }

  private async updateWakeLock(on: boolean): Promise<void> {
    const wl = (navigator as Navigator & { wakeLock?: { request(t: 'screen'): Promise<WakeLockLike> } }).wakeLock;
    if (on && !this.wakeLock && wl && document.visibilityState === 'visible') {
      try {
        const lock = await wl.request('screen');
        this.wakeLock = lock;
        // The browser drops the lock whenever the tab is hidden; it is asked for again on return.
        lock.addEventListener?.('release', () => {
          if (this.wakeLock === lock) this.wakeLock = null;
        });
      } catch {
        this.log('warning', 'The screen wake lock was refused; set the laptop not to sleep during a run.');
      }
    } else if (!on && this.wakeLock) {
      await this.wakeLock.release().catch(() => undefined);
      this.wakeLock = null;
    }
  }

  // ── driving ──────────────────────────────────────────────────────────────
  private emergencyStop(): void {
    this.session.send({ type: 'estop' });
    this.estopActive = true;
    this.estopBtn.dataset.active = 'true';
    this.log('warning', 'Emergency stop by the user.');
  }

  private release(): void {
    this.session.send({ type: 'release-estop' });
    this.estopActive = false;
    this.estopBtn.dataset.active = 'false';
  }

  private block(kind: 'move' | 'turn', sign: number): void {
    const ps = this.pageSettings;
    if (!ps) return;
    if (kind === 'move') {
      this.session.send({ type: 'block-move', distance_mm: sign * ps.number(PAGE_KEYS.blockDistance), speed_mm_s: ps.number(PAGE_KEYS.blockSpeed) });
    } else {
      this.session.send({ type: 'block-turn', angle_deg: sign * ps.number(PAGE_KEYS.blockAngle), speed_deg_s: ps.number(PAGE_KEYS.blockTurnSpeed) });
    }
  }

  // ── viewports ────────────────────────────────────────────────────────────
  private scene = (): Scene => {
    const s = this.session;
    const plan = s.plan;
    const snap = s.snapshot;
    const emulating = !!plan;
    return {
      grid_mm: this.pageSettings?.number(PAGE_KEYS.grid) ?? NaN,
      width_mm: plan ? plan.width_px * plan.mm_per_px : DEFAULT_ROOM_MM,
      height_mm: plan ? plan.height_px * plan.mm_per_px : DEFAULT_ROOM_MM,
      physical: plan ? { image: plan.image, mm_per_px: plan.mm_per_px } : null,
      heat: s.heat,
      exploration: s.exploration,
      tracked: snap?.pose ?? null,
      tracked_heading_uncertainty_deg: snap?.localisation?.scan
        ? 2 * snap.localisation.scan.sd_heading_deg
        : snap?.localisation?.heading.right_angled ? snap.localisation.heading.heading_uncertainty_deg : null,
      tracked_position_cov_mm2: positionCov(snap?.localisation?.scan ?? snap?.localisation?.position),
      truth: emulating ? s.truth : null,
      path_mm: s.path,
      // The Core's snapshot (CoreSnapshot, declared from the Rust struct) carries no planned path:
      // these layers stay empty; the editors' viewport tools draw the nav points and their curve.
      nav_points_mm: [],
      curves_mm: [],
      home_base: emulating ? s.emulatorBase : null,
      known_base: snap?.home_base ?? null,
    };
  };

  private addViewport(doc: Document = document, into: HTMLElement = this.views, scene: () => Scene = this.scene): Viewport {
    const n = this.viewports.length + 1;
    const v = new Viewport(doc, scene, {
      title: `Viewport ${n}`,
      onPopOut: doc === document ? (vp) => this.popOut(vp) : undefined,
      onClose: doc === document && n > 1 ? (vp) => this.removeViewport(vp) : undefined,
      tools: this.editors.tools,
      onChange: () => this.layoutChanged(),
    });
    v.root.dataset.viewport = String(n);
    if (into === this.views) into.insertBefore(v.root, this.camera.picture);
    else into.append(v.root);
    this.viewports.push(v);
    return v;
  }

  private removeViewport(v: Viewport): void {
    v.dispose();
    this.viewports.splice(this.viewports.indexOf(v), 1);
    this.layoutChanged();
  }

  /** A viewport in its own window, e.g. to share on a call while this window drives. */
  private popOut(v: Viewport): void {
    const w = window.open('', '', 'popup,width=900,height=650');
    if (!w) {
      this.log('warning', 'The browser blocked the pop-out window; allow pop-ups for this site.');
      return;
    }
    w.document.title = 'emss viewport';
    copyStyleSheets(document, w.document); // the app's CSS (web/src/app/app.css), as this page has it
    w.document.body.className = 'emss-popout';
    // Every window that shows the robot can stop it: its own E-STOP button and keys.
    const estop = btn('E-STOP', () => this.emergencyStop(), { class: 'estop popout-estop', title: 'Emergency stop (Space or Escape)' });
    w.document.body.append(estop);
    w.addEventListener('keydown', (e) => {
      if (e.code === 'Escape' || e.code === 'Space') {
        e.preventDefault();
        this.emergencyStop();
      }
    });
    // The pop-out's robot comes from the core worker (the view feed), pulled on the pop-out's own
    // animation frames: this window may be hidden or minimised and draw nothing meanwhile.
    const feed = new ViewFeedClient(new BroadcastChannel(VIEW_FEED_CHANNEL), (cw, ch) => Object.assign(w.document.createElement('canvas'), { width: cw, height: ch }), () => w.performance.now());
    const scene = (): Scene => {
      const snap = feed.live ? feed.snapshot : null;
      return { ...this.scene(), heat: feed.heat, exploration: feed.exploration, tracked: snap?.pose ?? null, path_mm: feed.trail, known_base: snap?.home_base ?? null };
    };
    const moved = this.addViewport(w.document, w.document.body, scene);
    moved.camera = { ...v.camera };
    moved.setView(v.layers, v.following);
    this.popouts.add(w);
    let drawn = 0;
    if (import.meta.env.DEV || import.meta.env.MODE === 'test') {
      (w as Window & { __emssView?: unknown }).__emssView = { drawn: () => drawn, received: () => feed.framesReceived, pose: () => scene().tracked };
    }
    const loop = (): void => {
      if (w.closed || this.disposed) return;
      feed.pull();
      moved.frame();
      drawn += 1;
      w.requestAnimationFrame(loop);
    };
    w.requestAnimationFrame(loop);
    w.addEventListener('pagehide', () => {
      feed.close();
      this.popouts.delete(w);
      const i = this.viewports.indexOf(moved);
      if (i >= 0) this.viewports.splice(i, 1);
    });
  }

  // ── per frame ────────────────────────────────────────────────────────────
  private frame(now: number): void {
    if (this.disposed) return;
    this.pageFrames += 1;
    this.session.pump(now);
    if (this.session.link === 'connected') this.driver.step(now);
    if (!this.drawingPaused) for (const v of this.viewports) if (v.doc === document) v.frame();
    this.history.render();
    this.serialPanel.render(this.tab === 'serial');
    this.sensors.render(this.tab === 'sensors');
    this.plots.render(this.tab === 'plots');
    this.renderReadout();
    this.battery.render(this.session.snapshot, this.editors.taskEditor?.rows ?? []);
    this.updateSafetyBanner();
    this.editors.frame(now);
    this.raf = requestAnimationFrame((t) => this.frame(t));
  }

  private renderReadout(): void {
    const s = this.session.snapshot;
    if (!s) return;
    const p = s.pose;
    this.readout.textContent =
      `Tracked x ${p.x_mm.toFixed(0)} mm, y ${p.y_mm.toFixed(0)} mm, θ ${p.heading_deg.toFixed(1)}° · ` +
      `wheels L ${s.wheels.left_mm_s.toFixed(0)} R ${s.wheels.right_mm_s.toFixed(0)} mm/s · mode ${s.mode}`;
    const wd = s.watchdog;
    if (wd?.tripped) this.setBanner(`Watchdog stop: ${wd.reason ?? 'no sensor frame within controller.watchdog_ms'}. Press “Release E-STOP / resume” to drive again.`);
    else if (s.emergency_stop) this.setBanner('Emergency stop is active. Press “Release E-STOP / resume” to drive again.');
    else if (!this.estopActive && this.banner.textContent?.startsWith('Emergency')) this.setBanner('');
  }

  /** The starting charge as the user left it (the emulator's default, 2700 mAh, the first time). */
  private loadStartCharge(): void {
    type Saved = { value?: unknown; unit?: unknown } | null;
    const read = (): Saved => {
      try {
        return JSON.parse(localStorage.getItem(START_CHARGE_STORAGE_KEY) ?? 'null') as Saved;
      } catch {
        return null;
      }
    };
    const saved = read();
    const unit = saved?.unit === '%' ? '%' : 'mAh';
    this.chargeUnit.value = unit;
    this.chargeInput.max = unit === '%' ? '100' : String(PACK_CAPACITY_MAH);
    this.chargeInput.value = typeof saved?.value === 'string' && saved.value !== '' ? saved.value : unit === '%' ? '90' : '2700';
  }

  private saveStartCharge(): void {
    try {
      startingChargeMah(this.chargeInput.value, this.chargeUnit.value === '%' ? '%' : 'mAh');
    } catch (e) {
      this.log('warning', (e as Error).message); // said now; Connect refuses it too
    }
    try {
      localStorage.setItem(START_CHARGE_STORAGE_KEY, JSON.stringify({ value: this.chargeInput.value, unit: this.chargeUnit.value }));
    } catch {
      // storage disabled: the value holds for this page
    }
  }

  private setBanner(text: string): void {
    if (this.banner.textContent !== text) this.banner.textContent = text;
  }

  private log(level: 'info' | 'warning' | 'error', message: string): void {
    this.history.add([{ time_ms: performance.now(), wall_ms: Date.now(), level, source: 'interface', message }]);
  }

  // ── Present view, layout, first visit ──────────────────────────────────────
  /** The Present view in its own tab (or the one opened before), fed by the core worker. */
  private openPresent(): void {
    const w = window.open(`${location.pathname}${location.search}#/present`, 'emss-present');
    if (!w) this.log('warning', 'The browser blocked the Present tab; allow pop-ups for this site, or open #/present in a new tab yourself.');
  }

  private addViewportSaved(): void {
    if (this.viewports.filter((x) => x.doc === document).length >= MAX_VIEWPORTS) {
      this.log('warning', `At most ${MAX_VIEWPORTS} viewports fit in the page; pop one out instead.`);
      return;
    }
    this.addViewport();
    this.layoutChanged();
  }

  /** The splits, their handles, and the first-visit overlay once the page is laid out. */
  private layoutShell(shell: HTMLElement): void {
    const sideSplit = h('div', { class: 'split split-x', id: 'split-side', role: 'separator', 'aria-orientation': 'vertical', title: 'Drag to widen or narrow the side column' });
    const dataSplit = h('div', { class: 'split split-y', id: 'split-data', role: 'separator', 'aria-orientation': 'horizontal', title: 'Drag to make the data panel taller or shorter' });
    this.views.prepend(sideSplit);
    this.panelBox.prepend(dataSplit);
    this.views.append(this.camera.picture);
    splitHandle(sideSplit, 'x', 1, () => this.layoutState.side_px, (px) => this.applySplits(shell, { ...this.layoutState, side_px: px }), SIDE_PX, () => this.layoutChanged());
    splitHandle(dataSplit, 'y', -1, () => this.layoutState.data_px, (px) => this.applySplits(shell, { ...this.layoutState, data_px: px }), DATA_PX, () => this.layoutChanged());
    this.applySplits(shell, this.layoutState);
    new ShortcutHelp(window);
    const storageOrNull = storage();
    const welcome = new FirstVisit([
      { target: this.transportSel, title: 'The emulator', text: 'no robot? Transport “Emulator” drives an emulated Create on a bundled floor plan (it starts on its own).' },
      { target: this.connectBtn, title: 'Connect', text: 'choose “Create (WebSerial)” and press Connect to reach a real Create over its serial cable.' },
      { target: this.joystick.root, title: 'The joystick', text: 'drag it, or hold the arrow keys / WASD; let go and the robot stops.' },
      { target: this.estopBtn, title: 'E-STOP', text: 'stops the robot at once; so do Space and Escape, from anywhere.' },
      { target: this.presentBtn, title: 'Present', text: 'opens a view-only tab with large figures, made for sharing on a call.' },
    ], storageOrNull);
    requestAnimationFrame(() => welcome.show());
  }

  private applySplits(shell: HTMLElement, l: InterfaceLayout): void {
    this.layoutState = { ...this.layoutState, side_px: l.side_px, data_px: l.data_px };
    shell.style.gridTemplateColumns = `${l.side_px}px minmax(0, 1fr)`;
    shell.style.gridTemplateRows = `minmax(0, 1fr) ${l.data_px}px`;
  }

  /** The saved layout: as many viewports with their layers, the data tab. */
  private restoreLayout(): void {
    const l = this.layoutState;
    this.restoringLayout = true;
    for (const vl of l.viewports) this.addViewport().setView(vl.layers, vl.follow);
    (this.panelBox.querySelector(`#tab-${l.tab}`) as HTMLButtonElement | null)?.click();
    this.restoringLayout = false;
  }

  private layoutChanged(): void {
    if (this.restoringLayout) return;
    const views = this.viewports.filter((v) => v.doc === document).map((v) => ({ layers: { ...v.layers }, follow: v.following }));
    this.layoutState = { ...this.layoutState, tab: this.tab, viewports: views.length ? views : defaultLayout().viewports };
    saveLayout(storage(), this.layoutState);
  }

  private resetLayout(): void {
    clearLayout(storage());
    for (const v of this.viewports.filter((x) => x.doc === document).slice(1)) v.dispose();
    const first = this.viewports.find((x) => x.doc === document);
    this.viewports.splice(0, this.viewports.length, ...this.viewports.filter((x) => x.doc !== document || x === first));
    const d = defaultLayout();
    this.restoringLayout = true;
    first?.setView(d.viewports[0]!.layers, true);
    (this.panelBox.querySelector(`#tab-${d.tab}`) as HTMLButtonElement | null)?.click();
    this.restoringLayout = false;
    this.applySplits(this.root.querySelector('.emss-if')!, d);
    this.layoutState = d;
    this.log('info', 'The layout is back to its defaults.');
  }

  /** What the e2e tests and the browser benchmark read (development builds and tests only). */
  debugHook() {
    return {
      link: () => this.session.link,
      snapshot: () => this.session.snapshot,
      truth: () => this.session.truth,
      /** The tracked position's uncertainty as the viewports are given it (the ellipse). */
      trackedUncertainty: () => ({ cov_mm2: this.scene().tracked_position_cov_mm2 ?? null }),
      stats: () => this.session.stats,
      status: () => this.status.textContent,
      unplug: () => this.session.unplugEmulator(),
      mute: (ms: number) => this.session.muteEmulator(ms),
      sendRaw: (m: unknown) => this.session.sendRaw(m),
      viewports: () => this.viewports,
      heat: () => this.session.heat,
      exploration: () => ({ version: this.session.exploration.version, known_cells: this.session.explorationKnownCells, tiles: this.session.exploration.tiles.size }),
      history: () => this.history.text(),
      drive: (x: number, y: number) => this.session.send({ type: 'joystick', x, y }),
      pauseDrawing: (on: boolean) => (this.drawingPaused = on),
      /** The Plots panel (the browser benchmark times its drawing). */
      plots: () => this.plots,
      plan: () => this.session.plan?.name ?? null,
      savedSession: () => this.saver?.last ?? null,
      /** The page's heat and robot-map tiles as "col,row" keys, sorted (the e2e restore test compares them). */
      mapTiles: () => ({ heat: [...this.session.heat.tiles.keys()].sort(), exploration: [...this.session.exploration.tiles.keys()].sort() }),
      saveSession: () => this.saver?.flush(),
      /** The emulator's Home Base (floor frame) and its readable state (battery, docked, …). */
      emulatorBase: () => this.session.emulatorBase,
      emulatorState: () => this.session.emulatorState,
      /** Frames this window drew: none while it is hidden (the view-feed e2e test checks). */
      pageFrames: () => this.pageFrames,
      layout: () => this.layoutState,
      camera: () => this.camera,
      /** SHA-256 (hex) of the Core's maps blob, live or replayed (the e2e recording test compares them). */
      mapsDigest: async () => {
        await this.session.refreshMaps();
        const blob = this.session.maps?.blob;
        if (!blob) return null;
        const d = new Uint8Array(await crypto.subtle.digest('SHA-256', blob as Uint8Array<ArrayBuffer>));
        return Array.from(d, (b) => b.toString(16).padStart(2, '0')).join('');
      },
    };
  }
}

declare global {
  interface Window {
    /** The Interface's test handle: present in development builds and tests, never in production. */
    __emss?: ReturnType<InterfacePage['debugHook']>;
  }
}

interface WakeLockLike {
  release(): Promise<void>;
  addEventListener?(type: 'release', cb: () => void): void;
}

/** A number input for a setting: empty and disabled until `PageSettings.bind` fills in the value and range. */
function settingInput(step: number, aria: string): HTMLInputElement {
  return h('input', { type: 'number', step: String(step), 'aria-label': aria, disabled: '' });
}

/** localStorage, or null where the browser refuses it. */
function storage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

function hex4(n: number): string {
  return n.toString(16).padStart(4, '0');
}
