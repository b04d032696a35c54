/// <reference lib="webworker" />
// The dedicated worker that owns the Core and the link to the robot. A page timer or a hidden tab does not
// slow it: it advances on the robot's sensor bytes.
import { createCore, createCoreFromConfig, type CoreLike } from '../core/robot';
import { CoreLoop } from './core-loop';
import { HEARTBEAT_MS, type FromCore, type ToCore } from './messages';
import { WebSerialTransport, findGrantedPort, serialOf } from '../transport/webserial';
import { MessagePortTransport } from '../transport/emulator';
import type { Transport } from '../transport/transport';
import { classifySerialError } from '../transport/messages';
import { taskList } from '../core/tasks';
import { VIEW_FEED_CHANNEL, ViewFeedServer } from './view-feed';
import { handleEditorMessage, isEditorMessage } from './editor-messages';
import { JournalingCore, TappedTransport } from '../recording/journal';
import { readRecording } from '../recording/reader';
import { WorkerRecording, workerLink } from './recording-control';
import { ReplayLoop } from './replay-loop';
import { noFramesMessage } from '../core/models';

declare const self: DedicatedWorkerGlobalScope;

let loop: CoreLoop | null = null;
let core: JournalingCore | null = null;
/** The JSON the live Core was created with (a recording's start). */
let coreConfig: Record<string, unknown> = {};
let replay: ReplayLoop | null = null;

const post = (m: FromCore): void => self.postMessage(m);
/** `post` for what one connection (or replay) says: its link states carry its number. */
const postFor =
  (connection: number) =>
  (m: FromCore): void =>
    post(m.type === 'link' ? { ...m, connection } : m);
// The heartbeat runs on the worker's own timer, whatever the loop is doing: a worker stuck in a call
// (a hang in the core) stops sending it, and the page stops the robot itself.
setInterval(() => post({ type: 'alive' }), HEARTBEAT_MS);
const clock = {
  now: () => performance.now(),
  every: (ms: number, fn: () => void) => {
    const id = setInterval(fn, ms);
    return () => clearInterval(id);
  },
};
// Each recording's file is written by a worker of its own (runtime/recording-worker.ts); this thread
// keeps only the journal.
const recording = new WorkerRecording(
  (m, transfer) => self.postMessage(m, transfer ?? []),
  clock.every,
  () => workerLink(new Worker(new URL('./recording-worker.ts', import.meta.url), { type: 'module', name: 'emss-recording' })),
);

// The Present view and the pop-outs pull their frames from here over a BroadcastChannel, so they keep
// going while the Interface's window is hidden and draws nothing (runtime/view-feed.ts).
const feed =
  typeof BroadcastChannel === 'function'
    ? new ViewFeedServer(
        new BroadcastChannel(VIEW_FEED_CHANNEL),
        {
          link: () => loop?.linkState ?? 'idle',
          frame: (heat, exploration) => loop?.viewFrame(heat, exploration) ?? null,
          estop: () => loop?.command((c) => c.emergencyStop(), { urgent: true }),
          tasks: () => {
            if (!core || !loop || loop.failed) return null;
            try {
              return taskList(core.wasm);
            } catch (e) {
              loop.coreFailed(e);
              return null;
            }
          },
        },
        crypto.randomUUID(),
      )
    : null;

/** How long the emulator worker may take to come up before Connect fails, ms. */
const EMULATOR_START_MS = 20_000;

async function connect(m: Extract<ToCore, { type: 'connect' }>): Promise<void> {
  await disconnect();
  const say = postFor(m.connection);
  let transport: Transport;
  let reopen: (() => Promise<Transport>) | undefined;
  try {
    if (m.transport.kind === 'emulator') {
      transport = new MessagePortTransport(m.transport.port, EMULATOR_START_MS);
    } else {
      const info = m.transport.info;
      const baud = m.transport.baud; // the chosen robot model's
      transport = new WebSerialTransport(await findGrantedPort(self.navigator, info), baud);
      // A pulled cable: the same port is found again among the granted ones once it is back.
      reopen = async () => new TappedTransport(new WebSerialTransport(await findGrantedPort(self.navigator, info), baud), recording.hub);
    }
  } catch (e) {
    const err = classifySerialError(e, 'open');
    say({ type: 'link', state: 'error', kind: err.kind, message: err.message });
    return;
  }
  transport = new TappedTransport(transport, recording.hub);
  try {
    core = new JournalingCore(await createCore(m.settings, m.startPose), recording.hub);
    coreConfig = { ...m.settings, start_pose: m.startPose };
  } catch (e) {
    say({ type: 'link', state: 'error', kind: 'failed', message: `The core could not start: ${(e as Error).message ?? String(e)}` });
    return;
  }
  if (m.maps) {
    // Before the loop starts, so the first frame already shows the restored maps.
    try {
      core.importMaps(m.maps);
    } catch (e) {
      post({ type: 'notice', level: 'warning', message: `The saved maps were not restored: ${(e as Error).message ?? String(e)}. The maps start empty.` });
    }
  }
  await recording.connected(core, coreConfig, m.maps);
  loop = new CoreLoop(core, transport, clock, say, { reopen, noFramesMessage: noFramesMessage(m.settings.model ?? 'create') });
  // Not awaited: a port that never finishes opening must not hold up the Disconnect queued behind it.
  void loop.start();
}

async function openReplay(bytes: Uint8Array, connection: number): Promise<void> {
  await disconnect();
  const say = postFor(connection);
  try {
    const rec = await readRecording(bytes);
    replay = new ReplayLoop(rec, createCoreFromConfig, clock, say);
    await replay.start();
  } catch (e) {
    replay?.stop();
    replay = null;
    say({ type: 'link', state: 'error', kind: 'failed', message: `The recording cannot be replayed: ${String((e as Error).message ?? e)}` });
  }
}

async function disconnect(): Promise<void> {
  replay?.stop();
  replay = null;
  const l = loop;
  loop = null;
  if (l) await l.stop();
  await recording.ending(core);
  try {
    core?.free();
  } catch {
    // a core that trapped cannot be freed; the worker's memory goes with the next core
  }
  core = null;
}

/**
 * Connect, disconnect and replay run one after another. Overlapping ones (a restored session's connect
 * beside the page's own) would interleave at their awaits and leave two loops running, the older one
 * still posting frames from a Core the page no longer shows.
 */
let lifecycle: Promise<void> = Promise.resolve();
function inTurn(op: () => Promise<void>): void {
  lifecycle = lifecycle.then(op).catch((e: unknown) => {
    post({ type: 'link', state: 'error', kind: 'failed', message: `The link could not change state: ${String((e as Error)?.message ?? e)}` });
  });
}

// The port coming back is worth an attempt at once, not at the end of the back-off.
(serialOf(self.navigator) as unknown as EventTarget | null)?.addEventListener?.('connect', () => loop?.retryNow());

// Whatever escapes the loop (an exception in a message handler, a rejected promise) is the core
// failing: the robot gets its stop and the port is closed, as for a trap inside a tick.
self.addEventListener('error', (ev) => {
  if (!loop) return;
  ev.preventDefault();
  loop.coreFailed(ev.error ?? ev.message);
});
self.addEventListener('unhandledrejection', (ev) => {
  if (!loop) return;
  ev.preventDefault();
  loop.coreFailed(ev.reason);
});

/** The editors' commands a replay answers: it shows the recorded Core, it does not take orders. */
const REPLAY_READS = new Set(['tasks', 'env-info']);

self.onmessage = (ev: MessageEvent<ToCore>) => {
  const r = ev.data as unknown;
  if (replay && isEditorMessage(r) && !REPLAY_READS.has(r.command.cmd)) {
    self.postMessage({ type: 'editor-reply', id: r.id, ok: false, error: 'This is a replay of a recording: it cannot be changed. Disconnect to end it.' });
    return;
  }
  if (handleEditorMessage(ev.data, { core: () => replay?.replayCore ?? core, advance: () => loop?.command(() => undefined), post: (r) => self.postMessage(r) })) return;
  const m = ev.data;
  // Fault injection for tests/e2e/runtime-faults.e2e.ts: a Rust panic inside a core call. Development
  // builds and tests only; the production bundle has no such message.
  if ((import.meta.env.DEV || import.meta.env.MODE === 'test') && (m as { type: string }).type === 'test-panic') {
    const message = String((m as { message?: unknown }).message ?? 'test panic');
    loop?.command(() => core?.faultInjectionPanic(message));
    return;
  }
  // A fault in the recording worker (tests/e2e/recording.e2e.ts): the recording must end, the Core not.
  if ((import.meta.env.DEV || import.meta.env.MODE === 'test') && (m as { type: string }).type === 'test-record-fault') {
    const f = m as { kind?: unknown; message?: unknown };
    recording.testFault(f.kind === 'hang' ? 'hang' : 'throw', String(f.message ?? 'test fault'));
    return;
  }
  switch (m.type) {
    case 'connect':
      inTurn(() => connect(m));
      return;
    case 'disconnect':
      inTurn(() => disconnect().then(() => post({ type: 'link', state: 'idle', connection: m.connection })));
      return;
    case 'view-map':
      feed?.setMap(m.map);
      return;
    case 'export-maps': {
      let blob: Uint8Array | null = null;
      if (replay?.replayCore) blob = replay.replayCore.exportMaps();
      else if (core && loop && !loop.failed) {
        try {
          blob = core.exportMaps();
        } catch (e) {
          loop.coreFailed(e);
          blob = null;
        }
      }
      const reply: FromCore = { type: 'maps', blob };
      self.postMessage(reply, blob ? [blob.buffer as ArrayBuffer] : []);
      return;
    }
    case 'record-camera':
      recording.camera(m.jpeg);
      return;
    case 'record':
      void recording.set(m.on, m.map, core && loop && !loop.failed ? { core, config: coreConfig } : null);
      return;
    case 'replay-open':
      inTurn(() => openReplay(m.bytes, m.connection));
      return;
    case 'replay-control':
      void replay?.control(m);
      return;
    case 'frame': {
      const reply = (replay ?? loop)?.frame(m.heat_version, m.exploration_version);
      if (!reply) return;
      const transfer = [
        reply.serial.rx.buffer,
        reply.serial.tx.buffer,
        ...(reply.heat?.tiles.map((t) => t.rgba.buffer) ?? []),
        ...(reply.exploration?.tiles.map((t) => t.rgba.buffer) ?? []),
      ];
      self.postMessage(reply, transfer as Transferable[]);
      return;
    }
    default:
      // A replay takes no commands: its Core does what the recorded one did.
      if (replay) return;
      loop?.command((c) => applyCommand(c, m), { urgent: m.type === 'estop' });
  }
};

function applyCommand(c: CoreLike, m: ToCore): Uint8Array | void {
  switch (m.type) {
    case 'joystick':
      return c.setJoystick(m.x, m.y);
    case 'estop':
      return c.emergencyStop();
    case 'release-estop':
      return c.releaseEmergencyStop();
    case 'block-move':
      return c.blockMove(m.distance_mm, m.speed_mm_s);
    case 'block-turn':
      return c.blockTurn(m.angle_deg, m.speed_deg_s);
    default:
      return;
  }
}
