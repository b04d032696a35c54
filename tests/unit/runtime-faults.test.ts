// "A real Create is safe with emss": the core worker loop under faults, against the fake serial port on
// real Web Streams and a scripted Core. Each fault ends in a stop on the wire; what the session keeps
// and what the page is told are checked too. Figures for docs/RELIABILITY.md are printed.
import { afterEach, beforeEach, describe, expect, it } from 'vitest';
import { CoreLoop, LOG_DRAIN_MS, NO_FRAME_MS, RECONNECT_BACKOFF_MS } from '../../web/src/runtime/core-loop';
import type { FromCore } from '../../web/src/runtime/messages';
import { WebSerialTransport } from '../../web/src/transport/webserial';
import { STOP_BYTES } from '../../web/src/transport/transport';
import { MESSAGES } from '../../web/src/transport/messages';
import { FakePort, FakeSerial, streamFrame, tick } from './webserial-fake';
import { CORE_LOG_CAPACITY, ManualClock, ScriptedCore } from './loop-fixtures';

const unhandled: unknown[] = [];
const onUnhandled = (r: unknown): void => void unhandled.push(r);
beforeEach(() => {
  unhandled.length = 0;
  process.on('unhandledRejection', onUnhandled);
});
afterEach(() => {
  process.off('unhandledRejection', onUnhandled);
  expect(unhandled).toEqual([]);
});

const STOP = [...STOP_BYTES];

/** Index of the last STOP_BYTES in the bytes written, or -1. */
function lastStop(bytes: number[]): number {
  for (let i = bytes.length - STOP.length; i >= 0; i--) if (STOP.every((b, k) => bytes[i + k] === b)) return i;
  return -1;
}

function links(posted: FromCore[]): Extract<FromCore, { type: 'link' }>[] {
  return posted.filter((m): m is Extract<FromCore, { type: 'link' }> => m.type === 'link');
}

async function setup(opts: { reconnect?: boolean } = {}) {
  const serial = new FakeSerial();
  const port = new FakePort();
  serial.granted.push(port);
  const core = new ScriptedCore();
  const clock = new ManualClock();
  const posted: FromCore[] = [];
  const reopenedAt: number[] = [];
  let present = true;
  const reopen = async () => {
    reopenedAt.push(clock.t);
    const p = (await serial.getPorts())[0];
    if (!present || !p) throw new Error('no port');
    return new WebSerialTransport(p);
  };
  const loop = new CoreLoop(core, new WebSerialTransport(port), clock, (m) => posted.push(m), opts.reconnect ? { reopen } : {});
  await loop.start();
  await tick();
  port.send(streamFrame([7, 0]));
  await tick();
  expect(loop.linkState).toBe('connected');
  return {
    serial, port, core, clock, posted, loop, reopenedAt,
    setPresent: (v: boolean) => void (present = v),
  };
}

describe('the core failing stops the robot, frees the port and says why', () => {
  it('a WebAssembly trap in a tick: the stop goes out at once, the port is closed and can be opened again', async () => {
    const { port, core, posted, loop } = await setup();
    core.joy = [0, 1];
    port.send(streamFrame([7, 0]));
    await tick();
    expect(port.writtenBytes().slice(-5)).toEqual([145, 0, 200, 0, 200]);
    const before = port.writtenBytes().length;
    core.throwError = new WebAssembly.RuntimeError('unreachable');
    core.panicMessage = 'panicked at engine/src/brain/mod.rs:42:9:\nindex out of bounds: the len is 3 but the index is 7';
    port.send(streamFrame([7, 0]));
    // The stop is written in the same turn as the failure, before any await.
    await Promise.resolve();
    const after = port.writtenBytes();
    expect(lastStop(after)).toBeGreaterThanOrEqual(before);
    console.log(`core trap → stop on the wire: ${after.length - before} bytes after the trap, same turn (0 ms)`);
    await tick(250);
    expect(port.closed).toBe(1);
    const last = links(posted).at(-1)!;
    expect(last).toMatchObject({ state: 'error', kind: 'failed' });
    expect(last.message).toMatch(/panicked at engine\/src\/brain\/mod\.rs:42:9/);
    expect(last.message).toMatch(/index out of bounds/);
    expect(last.message).toMatch(/stop/);
    expect(loop.linkState).toBe('error');
    // No more calls into the dead core: frames carry no snapshot, commands are ignored.
    expect(loop.frame(0).snapshot).toBeNull();
    loop.command((c) => c.setJoystick(0, 1));
    // The port is free: a fresh transport opens it (no "another program has the port").
    const again = new WebSerialTransport(port);
    await again.open();
    expect(again.state).toBe('open');
    await again.close();
  });

  it('a trap without a panic message names the trap', async () => {
    const { port, core, posted } = await setup();
    core.throwError = new WebAssembly.RuntimeError('unreachable');
    port.send(streamFrame([7, 0]));
    await tick();
    expect(links(posted).at(-1)?.message).toMatch(/^The core failed: RuntimeError: unreachable\. The robot was sent a stop/);
  });

  it('an exception while feeding bytes to the core also stops and closes', async () => {
    const { port, core, posted } = await setup();
    core.onSerialBytes = () => {
      throw new WebAssembly.RuntimeError('memory access out of bounds');
    };
    const before = port.writtenBytes().length;
    port.send([1]);
    await tick(250);
    expect(lastStop(port.writtenBytes())).toBeGreaterThanOrEqual(before);
    expect(port.closed).toBe(1);
    expect(links(posted).at(-1)?.message).toMatch(/RuntimeError: memory access out of bounds/);
  });

  it('an exception in a frame request (snapshot) stops and closes', async () => {
    const { port, core, posted, loop } = await setup();
    core.snapshot = () => {
      throw new WebAssembly.RuntimeError('unreachable');
    };
    const before = port.writtenBytes().length;
    expect(loop.frame(0).snapshot).toBeNull();
    await tick(250);
    expect(lastStop(port.writtenBytes())).toBeGreaterThanOrEqual(before);
    expect(port.closed).toBe(1);
    expect(links(posted).at(-1)).toMatchObject({ state: 'error', kind: 'failed' });
  });

  it('an error that escaped the loop (the worker`s error handler) takes the same path', async () => {
    const { port, posted, loop } = await setup();
    const before = port.writtenBytes().length;
    loop.coreFailed(new TypeError('x is undefined'));
    await tick(250);
    expect(lastStop(port.writtenBytes())).toBeGreaterThanOrEqual(before);
    expect(port.closed).toBe(1);
    expect(links(posted).at(-1)?.message).toMatch(/TypeError: x is undefined/);
  });
});

describe('cable pulled and plugged back: the same session goes on', () => {
  it('retries with back-off, keeps the Core, re-sends the start-up and starts stopped', async () => {
    const { port, core, clock, posted, loop, reopenedAt, setPresent } = await setup({ reconnect: true });
    core.joy = [0, 1];
    core.estop = false;
    port.send(streamFrame([7, 0]));
    await tick();
    expect(port.writtenBytes().slice(-5)).toEqual([145, 0, 200, 0, 200]);
    setPresent(false);
    const t0 = clock.t;
    port.pull();
    await tick(250);
    expect(core.disconnects).toBe(1);
    expect(core.motionStops).toBe(1);
    expect(core.joy).toEqual([0, 0]);
    expect(loop.linkState).toBe('connecting');
    expect(links(posted).at(-1)?.message).toMatch(/Reconnecting… \(attempt 1, in 0\.5 s\)/);
    // While the port is away: attempts at 0.5, 1, 2, 4, 4 s gaps, and the Core is not ticked.
    const ticksBefore = core.ticks.length;
    for (let i = 0; i < 12 * 10; i++) {
      clock.advance(100);
      await tick();
    }
    expect(core.ticks.length).toBe(ticksBefore);
    const gaps = reopenedAt.map((t, i) => t - (i ? reopenedAt[i - 1]! : t0));
    expect(gaps.slice(0, 5)).toEqual([500, 1000, 2000, 4000, 4000]);
    expect(Math.max(...gaps)).toBe(RECONNECT_BACKOFF_MS.at(-1));
    const attempts = links(posted).filter((m) => /Reconnecting…/.test(m.message ?? ''));
    expect(attempts.at(-1)?.message).toMatch(new RegExp(`attempt ${reopenedAt.length + 1}`));
    // The user presses E-STOP meanwhile: the Core takes it, nothing goes on the wire.
    const writtenWhileAway = port.written.length;
    loop.command((c) => c.emergencyStop());
    expect(port.written.length).toBe(writtenWhileAway);
    // The cable goes back in: the next attempt opens it, the start-up goes out again, then a stop.
    setPresent(true);
    const startupsBefore = core.startups;
    const writtenBefore = port.writtenBytes().length;
    const tBack = clock.t;
    for (let i = 0; i < 45 && loop.linkState !== 'connected'; i++) {
      clock.advance(100);
      await tick();
      if (port.readable && core.startups > startupsBefore) port.send(streamFrame([7, 0]));
      await tick();
    }
    expect(loop.linkState).toBe('connected');
    console.log(`reconnect: connected again ${clock.t - tBack} ms after the port came back (back-off 4 s cap)`);
    expect(core.startups).toBe(startupsBefore + 1);
    const fresh = port.writtenBytes().slice(writtenBefore);
    expect(fresh.slice(0, 6)).toEqual([128, 131, 148, 2, 19, 20]);
    expect(fresh.slice(6, 11)).toEqual(STOP);
    // The same Core object (its state is the session), the emergency stop kept, the robot stopped.
    expect(core.estop).toBe(true);
    expect(core.fed.length).toBeGreaterThan(0);
    expect(port.writtenBytes().slice(-5)).toEqual(STOP);
    expect(links(posted).at(-1)).toMatchObject({ state: 'connected' });
    expect(links(posted).at(-1)?.message).toMatch(/Reconnected/);
    await loop.stop();
  });

  it('the stop goes out right after the start-up, before the first tick, whatever the Core would do', async () => {
    const { port, core, clock, loop, setPresent } = await setup({ reconnect: true });
    core.stopMotion = () => undefined; // a Core that would carry on with its last motion
    core.joy = [0, 1];
    setPresent(false);
    port.pull();
    await tick(250);
    setPresent(true);
    const before = port.writtenBytes().length;
    for (let i = 0; i < 10 && port.writtenBytes().length < before + 11; i++) {
      clock.advance(100);
      await tick();
    }
    const fresh = port.writtenBytes().slice(before);
    expect(fresh.slice(0, 6)).toEqual([128, 131, 148, 2, 19, 20]);
    expect(fresh.slice(6, 11)).toEqual(STOP);
    await loop.stop();
  });

  it("the serial port's 'connect' event retries at once instead of waiting out the back-off", async () => {
    const { port, clock, loop, reopenedAt, setPresent } = await setup({ reconnect: true });
    setPresent(false);
    port.pull();
    await tick(250);
    for (let i = 0; i < 40; i++) {
      clock.advance(100);
      await tick();
    }
    const n = reopenedAt.length;
    setPresent(true);
    loop.retryNow();
    await tick();
    expect(reopenedAt.length).toBe(n + 1);
    expect(reopenedAt.at(-1)).toBe(clock.t);
    await loop.stop();
  });

  it('Disconnect while reconnecting ends the attempts', async () => {
    const { port, clock, loop, reopenedAt, posted, setPresent } = await setup({ reconnect: true });
    setPresent(false);
    port.pull();
    await tick(250);
    await loop.stop();
    const n = reopenedAt.length;
    clock.advance(20_000);
    await tick();
    expect(reopenedAt.length).toBe(n);
    expect(links(posted).at(-1)).toMatchObject({ state: 'idle' });
  });

  it('without a way to reopen (the emulator) a pull still ends as "disconnected"', async () => {
    const { port, loop, posted } = await setup();
    port.pull();
    await tick(250);
    expect(loop.linkState).toBe('disconnected');
    expect(links(posted).at(-1)).toMatchObject({ state: 'disconnected' });
  });
});

describe('recoverable serial errors do not end the link', () => {
  for (const name of ['BufferOverrunError', 'FramingError', 'ParityError', 'BreakError']) {
    it(`${name}: the reader is re-acquired, bytes keep coming, the log says what happened`, async () => {
      const { port, core, posted, loop } = await setup({ reconnect: true });
      const fedBefore = core.fed.length;
      port.glitch(name);
      await tick(20);
      port.send(streamFrame([7, 3]));
      await tick(20);
      expect(loop.linkState).toBe('connected');
      expect(core.fed.length).toBe(fedBefore + streamFrame([7, 3]).length);
      expect(core.disconnects).toBe(0);
      const notice = posted.find((m) => m.type === 'notice');
      expect(notice).toMatchObject({ level: 'warning' });
      expect(notice?.type === 'notice' && notice.message).toMatch(/^Serial .*reading goes on/);
      expect(port.closed).toBe(0);
      await loop.stop();
    });
  }

  it('a NetworkError (device lost) still ends the link', async () => {
    const { port, loop } = await setup();
    port.pull();
    await tick(250);
    expect(loop.linkState).toBe('disconnected');
  });
});

describe('"connected" means the first valid sensor frame', () => {
  it(`bytes without a valid frame for ${NO_FRAME_MS} ms say so, stop and close`, async () => {
    const port = new FakePort();
    const core = new ScriptedCore();
    const clock = new ManualClock();
    const posted: FromCore[] = [];
    const loop = new CoreLoop(core, new WebSerialTransport(port), clock, (m) => posted.push(m));
    await loop.start();
    await tick();
    // Another device at this baud rate: a steady drizzle of bytes that never frames.
    for (let i = 0; i < NO_FRAME_MS / 100 - 1; i++) {
      port.send([0x55, 0xaa, 19, 9, 1, 2]);
      await tick();
      clock.advance(100);
    }
    expect(loop.linkState).toBe('connecting');
    port.send([0x55]);
    await tick();
    clock.advance(200);
    expect(loop.linkState).toBe('error');
    const last = links(posted).at(-1)!;
    expect(last).toMatchObject({ kind: 'no-frames' });
    expect(last.message).toBe(MESSAGES['no-frames']);
    expect(last.message).toMatch(/bytes arrive but no valid frame — is the Create at 57600 baud, or is this another device\?/i);
    await tick(250);
    expect(port.writtenBytes().slice(-5)).toEqual(STOP);
    expect(port.closed).toBe(1);
  });
});

describe("the Core's log is drained by the worker while nobody looks", () => {
  it(`a hidden page (no frames for 20 s) loses none of ${3 * CORE_LOG_CAPACITY} entries from the ${CORE_LOG_CAPACITY}-entry ring`, async () => {
    const { core, clock, loop } = await setup();
    loop.frame(0); // the page's last frame before the tab is hidden
    const total = 3 * CORE_LOG_CAPACITY;
    // 300 entries a second (a busy task's log), far faster than the ring would survive for 20 s.
    for (let i = 0; i < total; i++) {
      core.logLine(`entry ${i}`);
      if (i % 15 === 14) clock.advance(50);
    }
    clock.advance(LOG_DRAIN_MS);
    const f = loop.frame(0);
    const got = f.snapshot!.log.map((e) => e.message);
    expect(got.length).toBe(total);
    expect(got[0]).toBe('entry 0');
    expect(got.at(-1)).toBe(`entry ${total - 1}`);
    expect(loop.frame(0).snapshot!.log).toEqual([]);
    await loop.stop();
  });
});
