/// <reference lib="webworker" />
// The emulated Create in a worker of its own, paced in real time: it reads command bytes from its port and
// writes the bytes a Create would send, exactly like the far end of a serial cable.
import { createEmulator, type RobotEmulator } from '../core/robot';
import type { PortMessage } from '../core/types';
import type { FromEmulator, ToEmulator } from './messages';
import { STOP_BYTES } from '../transport/transport';

declare const self: DedicatedWorkerGlobalScope;

const STEP_MS = 15;
const TRUTH_EVERY_MS = 50;

let emu: RobotEmulator | null = null;
let port: MessagePort | null = null;
let timer: ReturnType<typeof setInterval> | null = null;
let mutedUntil = 0;

const post = (m: FromEmulator): void => self.postMessage(m);

/** Bumped by every start and stop: a start whose emulator finishes loading after a stop must not run. */
let generation = 0;

function stop(): void {
  generation += 1;
  if (timer) clearInterval(timer);
  timer = null;
  port?.close();
  port = null;
  emu?.free();
  emu = null;
}

async function start(m: Extract<ToEmulator, { type: 'start' }>): Promise<void> {
  stop();
  const mine = generation;
  let created: RobotEmulator;
  try {
    created = await createEmulator(m);
  } catch (e) {
    if (mine === generation) post({ type: 'error', message: `The emulator could not start: ${String(e)}` });
    return;
  }
  if (mine !== generation) {
    created.free(); // stopped (or started again) while it loaded
    return;
  }
  emu = created;
  port = m.port;
  port.onmessage = (ev: MessageEvent<PortMessage>) => {
    if (ev.data.type === 'bytes') emu?.write(ev.data.bytes);
  };
  port.start();
  // The far end of the "cable" is powered: the Core's no-answer clock may start.
  port.postMessage({ type: 'ready' } satisfies PortMessage);
  let last = performance.now();
  let lastTruth = 0;
  timer = setInterval(() => {
    if (!emu || !port) return;
    const now = performance.now();
    // Advance by the real elapsed time (capped, so a stalled tab does not teleport the robot).
    const out = emu.advance(Math.min(now - last, 250));
    last = now;
    if (out.length && now >= mutedUntil) port.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage, [out.buffer]);
    if (now - lastTruth >= TRUTH_EVERY_MS) {
      lastTruth = now;
      post({ type: 'truth', pose: emu.truePose(), state: emu.state(), home_base: emu.homeBase() });
    }
  }, STEP_MS);
}

self.onmessage = (ev: MessageEvent<ToEmulator>) => {
  const m = ev.data;
  if (m.type === 'start') void start(m);
  else if (m.type === 'stop') stop();
  else if (m.type === 'halt') emu?.write(STOP_BYTES);
  else if (m.type === 'mute') mutedUntil = performance.now() + m.ms;
  else if (m.type === 'home-base') {
    if (!emu) return post({ type: 'home-base', id: m.id, ok: false, error: 'The emulator is not running: start it (Connect) to place its Home Base.', pose: null });
    try {
      if (m.pose) emu.setHomeBase(m.pose);
      else emu.removeHomeBase();
      post({ type: 'home-base', id: m.id, ok: true, pose: emu.homeBase() });
    } catch (e) {
      post({ type: 'home-base', id: m.id, ok: false, error: (e as Error).message ?? String(e), pose: emu.homeBase() });
    }
  }
  else if (m.type === 'unplug') {
    // The emulator's "cable pulled": the core side sees the same disconnect a serial port would give.
    port?.postMessage({ type: 'unplugged', reason: '' } satisfies PortMessage);
    stop();
  }
};
