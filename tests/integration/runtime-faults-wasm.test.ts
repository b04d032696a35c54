// The runtime's fault paths with the real WASM Core and the real WASM Emulator behind the fake serial
// port (real Web Streams), in simulated time: a Rust panic in the core and a cable pulled and plugged
// back. Truth is the emulator's wheels and pose: a real Create obeys its last command until told otherwise.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, emulatorFrom, type EmulatorLike, type RobotCore } from '../../web/src/core/robot';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import type { FromCore } from '../../web/src/runtime/messages';
import type { CoreSnapshot } from '../../web/src/core/types';
import { WebSerialTransport } from '../../web/src/transport/webserial';
import { FakePort, FakeSerial } from '../unit/webserial-fake';
import { squareRoomRgba } from '../support/rooms';

const MM_PER_PX = 20;
const SIZE_PX = 300; // a 6 m × 6 m room, walls far from the robot
const START = { x_mm: 1000, y_mm: 3000, heading_deg: 0 };
const STEP_MS = 15;

const room = (): Uint8Array => squareRoomRgba(SIZE_PX);

let wasm: Wasm;
beforeAll(async () => {
  wasm = await loadWasmInNode();
});

type Wheels = { left_mm_s: number; right_mm_s: number };

class SerialRig {
  t = 0;
  posted: FromCore[] = [];
  readonly port = new FakePort();
  readonly serial = new FakeSerial();
  readonly emu: EmulatorLike;
  readonly core: RobotCore;
  readonly loop: CoreLoop;
  plugged = true;
  panicOnTick: string | null = null;
  private delivered = 0;
  private timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];

  constructor() {
    this.serial.granted.push(this.port);
    this.emu = emulatorFrom(wasm, {
      rgba: room(), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: 3, noise: false,
    });
    this.core = coreFrom(wasm, { controller: 'block', tracker: 'arc', fullMode: false, exactEncoders: true }, START);
    const tick = this.core.tick.bind(this.core);
    // The test's way to make the real module panic mid-tick (not reachable from the app).
    this.core.tick = (now: number) => {
      if (this.panicOnTick) wasm.fault_injection_panic(this.panicOnTick);
      return tick(now);
    };
    const clock = {
      now: () => this.t,
      every: (ms: number, fn: () => void) => {
        const timer = { every: ms, next: this.t + ms, fn, on: true };
        this.timers.push(timer);
        return () => void (timer.on = false);
      },
    };
    const reopen = async () => {
      if (!this.plugged) throw new DOMException('No port.', 'NotFoundError');
      return new WebSerialTransport((await this.serial.getPorts())[0]!);
    };
    this.loop = new CoreLoop(this.core, new WebSerialTransport(this.port), clock, (m) => this.posted.push(m), { reopen });
  }

  wheels(): Wheels {
    return this.emu.state().wheels as Wheels;
  }

  pull(): void {
    this.plugged = false;
    this.port.pull();
  }

  /** Simulated time in 15 ms steps: bytes both ways (while plugged), then the loop's timers. */
  async run(ms: number): Promise<void> {
    for (let done = 0; done < ms; done += STEP_MS) {
      this.t += STEP_MS;
      this.deliverWrites();
      const out = this.emu.advance(STEP_MS);
      if (out.length && this.plugged && this.port.readable) this.port.send([...out]);
      await new Promise((r) => setImmediate(r));
      await new Promise((r) => setImmediate(r));
      this.deliverWrites();
      for (const timer of this.timers) {
        while (timer.on && timer.next <= this.t) {
          timer.next += timer.every;
          timer.fn();
        }
      }
    }
  }

  /** Runs until `done` or `limitMs`; returns the simulated ms it took. */
  async until(done: () => boolean, limitMs: number): Promise<number> {
    const t0 = this.t;
    while (!done() && this.t - t0 < limitMs) await this.run(STEP_MS);
    return this.t - t0;
  }

  private deliverWrites(): void {
    for (; this.delivered < this.port.written.length; this.delivered++) {
      if (this.plugged) this.emu.write(this.port.written[this.delivered]!);
    }
  }

  snap(): CoreSnapshot {
    return this.loop.frame(0).snapshot!;
  }
}

const moving = (w: Wheels): boolean => w.left_mm_s !== 0 || w.right_mm_s !== 0;
const lastLink = (posted: FromCore[]) => posted.filter((m) => m.type === 'link').at(-1) as Extract<FromCore, { type: 'link' }>;

describe('a Rust panic in the core (real WASM)', () => {
  it('stops the emulated Create, closes the port and the panic message reaches the page', async () => {
    const rig = new SerialRig();
    await rig.loop.start();
    await rig.run(300);
    expect(rig.loop.linkState).toBe('connected');
    rig.loop.command((c) => c.blockMove(2000, 300));
    await rig.until(() => moving(rig.wheels()), 1000);
    expect(moving(rig.wheels())).toBe(true);
    rig.panicOnTick = 'injected fault: wheel speed is NaN';
    const took = await rig.until(() => !moving(rig.wheels()), 1000);
    // The stop is written in the turn of the trap; the rig hands writes to the emulator each 15 ms step,
    // so the emulated wheels read 0 at most two steps after the step in which the core panicked.
    console.log(`core panic → emulated Create stopped within ${took} ms of simulated time (rig granularity ${STEP_MS} ms)`);
    expect(took).toBeLessThanOrEqual(2 * STEP_MS);
    const last = lastLink(rig.posted);
    expect(last).toMatchObject({ state: 'error', kind: 'failed' });
    expect(last.message).toMatch(/^The core panicked: panicked at .*panic\.rs:\d+:\d+:\ninjected fault: wheel speed is NaN\./);
    expect(last.message).not.toMatch(/unreachable/);
    await rig.run(300);
    expect(rig.port.closed).toBe(1);
    // The port opens again at once (a reconnect works without a reload), and the module makes a fresh Core.
    const again = new WebSerialTransport(rig.port);
    await again.open();
    await again.close();
    const fresh = coreFrom(wasm, { controller: 'block', tracker: 'arc', fullMode: false, exactEncoders: true }, START);
    expect(fresh.startupBytes().length).toBeGreaterThan(0);
    fresh.free();
    expect(wasm.take_panic_message()).toBeUndefined(); // taken once
  });
});

describe('cable pulled and plugged back (real WASM)', () => {
  it('the same Core goes on: pose, log and task list kept; the robot starts stopped', async () => {
    const rig = new SerialRig();
    await rig.loop.start();
    await rig.run(300);
    expect(rig.loop.linkState).toBe('connected');
    rig.core.wasm.add_task('test-move', '{}');
    const tasksBefore = rig.core.wasm.tasks_json();
    rig.loop.command((c) => c.blockMove(3000, 300));
    await rig.run(1000);
    expect(moving(rig.wheels())).toBe(true);
    const before = rig.snap();
    expect(before.pose.x_mm).toBeGreaterThan(START.x_mm + 200);

    rig.pull();
    await rig.run(3000); // away for 3 s: the Create, told nothing, drives on
    expect(moving(rig.wheels())).toBe(true);
    const away = rig.snap();
    expect(away.connected).toBe(false);
    expect(lastLink(rig.posted).message).toMatch(/Reconnecting… \(attempt \d+/);

    rig.plugged = true;
    const stopped = await rig.until(() => !moving(rig.wheels()), 6000);
    const back = stopped + (await rig.until(() => rig.loop.linkState === 'connected', 6000));
    console.log(`cable back after 3 s away → robot stopped ${stopped} ms later, "connected" at ${back} ms (simulated; the back-off's next attempt)`);
    expect(rig.loop.linkState).toBe('connected');
    expect(stopped).toBeLessThanOrEqual(4000 + 2 * STEP_MS);
    await rig.run(1500);
    expect(moving(rig.wheels())).toBe(false); // the block move is not resumed
    const after = rig.snap();
    // The same session: the pose went on from where it was (not reset to the start), the log continues.
    expect(after.pose.x_mm).toBeGreaterThanOrEqual(before.pose.x_mm - 1);
    expect(after.log.map((e) => e.message).join('\n')).toMatch(/start-up sent/);
    expect(after.log[0]!.seq).toBeGreaterThan(before.log.at(-1)?.seq ?? 0);
    expect(rig.core.wasm.tasks_json()).toBe(tasksBefore);
    expect(after.emergency_stop).toBe(false); // not latched by the reconnect…
    await rig.loop.stop();
  });

  it('…and an emergency stop pressed before or during the outage is still latched after it', async () => {
    const rig = new SerialRig();
    await rig.loop.start();
    await rig.run(300);
    rig.pull();
    await rig.run(600);
    rig.loop.command((c) => c.emergencyStop());
    rig.plugged = true;
    await rig.until(() => rig.loop.linkState === 'connected', 6000);
    await rig.run(300);
    expect(rig.snap().emergency_stop).toBe(true);
    expect(moving(rig.wheels())).toBe(false);
    await rig.loop.stop();
  });
});
