// The whole runtime path in Node, faster than real time: the real WASM Core in the worker loop (CoreLoop),
// talking over a real MessageChannel (MessagePortTransport) to the real WASM Emulator, stepped in 15 ms
// slices of simulated time. Truth is the emulator's pose and a room whose walls are known exactly.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, emulatorFrom, type EmulatorLike, type RobotCore } from '../../web/src/core/robot';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import { MessagePortTransport } from '../../web/src/transport/emulator';
import type { CoreSnapshot, PortMessage } from '../../web/src/core/types';
import type { FromCore } from '../../web/src/runtime/messages';
import { RESEND_MS } from '../../web/src/ui/interface/drive/driver';
import { squareRoomRgba } from '../support/rooms';

const MM_PER_PX = 20;
const SIZE_PX = 200; // a 4 m × 4 m room
const WALL_PX = 5; // walls 100 mm thick on every side
const START = { x_mm: 1000, y_mm: 2000, heading_deg: 0 };
const RADIUS_MM = 165;

const room = (): Uint8Array => squareRoomRgba(SIZE_PX, WALL_PX);

let wasmMod: Wasm;
let available = false;
beforeAll(async () => {
  wasmMod = await loadWasmInNode();
  available = typeof wasmMod.Core === 'function' && typeof wasmMod.Emulator === 'function';
});

class Rig {
  t = 0;
  posted: FromCore[] = [];
  private timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];
  emu: EmulatorLike;
  core: RobotCore;
  loop: CoreLoop;
  private emuPort: MessagePort;
  unplugged = false;

  constructor() {
    this.emu = emulatorFrom(wasmMod, {
      rgba: room(), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: 7, noise: false,
    });
    const ch = new MessageChannel();
    this.emuPort = ch.port1;
    this.emuPort.onmessage = (ev: MessageEvent<PortMessage>) => {
      if (ev.data.type === 'bytes') this.emu.write(ev.data.bytes);
    };
    // As the page's Session does: the emulator's noise is off, so its encoders are exact and the
    // tracker's `auto` calibration must apply none.
    const core = coreFrom(wasmMod, { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: true }, START);
    this.core = core;
    const clock = {
      now: () => this.t,
      every: (ms: number, fn: () => void) => {
        const timer = { every: ms, next: this.t + ms, fn, on: true };
        this.timers.push(timer);
        return () => void (timer.on = false);
      },
    };
    this.loop = new CoreLoop(core, new MessagePortTransport(ch.port2), clock, (m) => this.posted.push(m));
  }

  async start(): Promise<void> {
    await this.loop.start();
    await this.run(200);
  }

  private held: { x: number; y: number } | null = null;
  private heldSentAt = 0;

  /** Holds the joystick as the page's driver does: repeated every RESEND_MS (the Core's dead-man). */
  holdJoystick(x: number, y: number): void {
    this.held = x || y ? { x, y } : null;
    this.heldSentAt = this.t;
    this.loop.command((c) => c.setJoystick(x, y));
  }

  /** Simulated time in 15 ms steps: the emulator speaks, the messages are delivered, timers fire. */
  async run(ms: number): Promise<void> {
    for (let done = 0; done < ms; done += 15) {
      this.t += 15;
      if (this.held && this.t - this.heldSentAt >= RESEND_MS) {
        const { x, y } = this.held;
        this.heldSentAt = this.t;
        this.loop.command((c) => c.setJoystick(x, y));
      }
      const out = this.emu.advance(15);
      if (out.length && !this.unplugged) this.emuPort.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage);
      await new Promise((r) => setImmediate(r));
      await new Promise((r) => setImmediate(r));
      for (const timer of this.timers) {
        while (timer.on && timer.next <= this.t) {
          timer.next += timer.every;
          timer.fn();
        }
      }
    }
  }

  snap(): CoreSnapshot {
    return this.loop.frame(0).snapshot!;
  }
}

describe('core worker loop + WASM Core + WASM Emulator', () => {
  it('the maps blob round-trips into a new Core: the same bytes, heat tiles and robot-map tiles; a bad blob is refused', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    await rig.run(1500);
    rig.holdJoystick(0, 0);
    await rig.run(300);
    const blob = rig.core.exportMaps();
    const before = { heat: rig.core.heatTilesSince(0), exploration: rig.core.explorationTilesSince(0) };
    expect(before.heat.tiles.length).toBeGreaterThan(0);
    expect(before.exploration.known_cells).toBeGreaterThan(0);
    const fresh = coreFrom(wasmMod, { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: true }, START);
    expect(() => fresh.importMaps(blob.slice(0, 40))).toThrow(/maps not imported: map blob checksum .* the blob is corrupt/);
    expect(fresh.heatTilesSince(0).tiles.length).toBe(0); // a refused blob changes nothing
    fresh.importMaps(blob);
    expect(Array.from(fresh.exportMaps())).toEqual(Array.from(blob));
    const after = { heat: fresh.heatTilesSince(0), exploration: fresh.explorationTilesSince(0) };
    expect(after.heat.version).toBe(before.heat.version);
    expect(after.exploration.version).toBe(before.exploration.version);
    expect(after.exploration.known_cells).toBe(before.exploration.known_cells);
    const pixels = (t: typeof before.heat) => t.tiles.map((x) => [x.col, x.row, Array.from(x.rgba).join()]);
    expect(pixels(after.heat)).toEqual(pixels(before.heat));
    expect(pixels(after.exploration)).toEqual(pixels(before.exploration));
    fresh.free();
  });

  it('connects: start-up bytes make the emulator stream and the link goes connected', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    expect(rig.loop.linkState).toBe('connected');
    const s = rig.snap();
    expect(s.frames).toBeGreaterThan(5); // a frame every 15 ms
    expect(s.pose.x_mm).toBeCloseTo(START.x_mm, 6);
  });

  it('joystick forward for 1 s: tracked and true distance agree with the wheel speed', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    let said = 0;
    for (let i = 0; i < 1000 / 15; i++) {
      await rig.run(15);
      const w = rig.snap().wheels;
      said += ((w.left_mm_s + w.right_mm_s) / 2) * 0.015;
    }
    rig.holdJoystick(0, 0);
    await rig.run(300);
    const s = rig.snap();
    const truth = rig.emu.truePose();
    const tracked = s.pose.x_mm - START.x_mm;
    const moved = truth.x_mm - START.x_mm;
    console.log(`1 s forward: speed × time ${said.toFixed(1)} mm, tracked ${tracked.toFixed(1)} mm, true ${moved.toFixed(1)} mm`);
    expect(said).toBeGreaterThan(50);
    expect(Math.abs(tracked - said)).toBeLessThan(0.1 * said + 10);
    expect(Math.abs(tracked - moved)).toBeLessThan(3); // noise off: odometry is exact up to packet rounding
    expect(Math.abs(s.pose.y_mm - START.y_mm)).toBeLessThan(2);
  });

  it('driving at the wall: the robot stops outside it and the heat map turns red there', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    let maxX = 0;
    for (let i = 0; i < 40 && rig.snap().frames >= 0; i++) {
      await rig.run(500);
      maxX = Math.max(maxX, rig.emu.truePose().x_mm);
      const w = rig.snap().wheels;
      if (i > 2 && w.left_mm_s === 0 && w.right_mm_s === 0) break;
    }
    const wallX = (SIZE_PX - WALL_PX) * MM_PER_PX;
    const s = rig.snap();
    expect(s.wheels.left_mm_s).toBe(0);
    expect(s.wheels.right_mm_s).toBe(0);
    expect(maxX).toBeLessThanOrEqual(wallX - RADIUS_MM + 1);
    expect(maxX).toBeGreaterThan(wallX - RADIUS_MM - 900); // it got near (IR buffer or bumper)
    const heat = rig.loop.frame(0).heat!;
    let red = 0;
    let green = 0;
    for (const t of heat.tiles) {
      for (let i = 0; i < t.rgba.length; i += 4) {
        if (t.rgba[i + 3]! > 0 && t.rgba[i]! > t.rgba[i + 1]! + 40) red++;
        if (t.rgba[i + 3]! > 0 && t.rgba[i + 1]! > t.rgba[i]! + 40) green++;
      }
    }
    console.log(`heat after the wall: ${heat.tiles.length} tiles, ${green} green cells, ${red} red cells`);
    expect(green).toBeGreaterThan(100);
    expect(red).toBeGreaterThan(0);
  });

  it("driving at the wall: the robot's map (real WASM tiles) is Open along the path and Obstacle at the wall", async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    for (let i = 0; i < 40; i++) {
      await rig.run(500);
      const w = rig.snap().wheels;
      if (i > 2 && w.left_mm_s === 0 && w.right_mm_s === 0) break;
    }
    const end = rig.emu.truePose();
    const map = rig.loop.frame(0, 0).exploration!;
    expect(map.known_cells).toBeGreaterThan(0);
    // Rebuild cell centres from the tiles' placement and pixel order, then compare with the room.
    const n = map.tile_cells;
    const open: [number, number][] = [];
    const obstacles: [number, number][] = [];
    let painted = 0;
    for (const t of map.tiles) {
      for (let i = 0; i < n * n; i++) {
        const [r, g, b, a] = [t.rgba[4 * i]!, t.rgba[4 * i + 1]!, t.rgba[4 * i + 2]!, t.rgba[4 * i + 3]!];
        if (a === 0) continue;
        painted++;
        const centre: [number, number] = [(t.col * n + (i % n) + 0.5) * map.cell_mm, (t.row * n + Math.floor(i / n) + 0.5) * map.cell_mm];
        if (r > g + 100 && r > b + 100) obstacles.push(centre);
        else if (g > r + 100 && g > b + 50) open.push(centre);
      }
    }
    expect(painted).toBe(map.known_cells); // every known cell drawn once, Unknown transparent
    const wallX = (SIZE_PX - WALL_PX) * MM_PER_PX;
    console.log(`robot map: ${map.known_cells} known, ${open.length} open, ${obstacles.length} obstacle cells; end x ${end.x_mm.toFixed(0)}, wall ${wallX}`);
    for (let x = START.x_mm; x <= end.x_mm; x += map.cell_mm) {
      expect(open.some(([cx, cy]) => Math.abs(cx - x) <= map.cell_mm / 2 && Math.abs(cy - START.y_mm) <= map.cell_mm / 2), `open at x ${x}`).toBe(true);
    }
    expect(obstacles.length).toBeGreaterThan(0);
    for (const [cx, cy] of obstacles) {
      expect(Math.abs(cx - wallX), `obstacle (${cx}, ${cy})`).toBeLessThanOrEqual(150);
      expect(Math.abs(cy - START.y_mm), `obstacle (${cx}, ${cy})`).toBeLessThanOrEqual(300);
    }
    // Asking again from the current version: nothing changed while standing still.
    expect(rig.loop.frame(0, map.version).exploration!.tiles.length).toBe(0);
  });

  it('emergency stop: zero wheel speeds go out at once and the robot stops', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    await rig.run(500);
    rig.loop.command((c) => c.emergencyStop());
    await rig.run(60);
    const a = rig.emu.truePose();
    await rig.run(500);
    const b = rig.emu.truePose();
    expect(Math.hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm)).toBeLessThan(1);
    expect(rig.snap().emergency_stop).toBe(true);
  });

  it('Block Drive: a 500 mm move at 200 mm/s ends 500 mm ahead and stops by itself', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.loop.command((c) => c.blockMove(500, 200));
    await rig.run(4500);
    const truth = rig.emu.truePose();
    const s = rig.snap();
    console.log(`block move 500 mm: true ${(truth.x_mm - START.x_mm).toFixed(1)} mm, tracked ${(s.pose.x_mm - START.x_mm).toFixed(1)} mm`);
    expect(Math.abs(truth.x_mm - START.x_mm - 500)).toBeLessThan(15);
    expect(s.wheels.left_mm_s).toBe(0);
    expect(s.wheels.right_mm_s).toBe(0);
  });

  it('the stream stops (cable pulled at the robot): the core watchdog stops the robot', async (ctx) => {
    if (!available) return ctx.skip();
    const rig = new Rig();
    await rig.start();
    rig.holdJoystick(0, 1);
    await rig.run(300);
    rig.unplugged = true;
    await rig.run(400);
    const s = rig.snap();
    expect(s.watchdog.tripped).toBe(true);
    // The stop went to the robot: once bytes flow again it is standing.
    rig.unplugged = false;
    const a = rig.emu.truePose();
    await rig.run(300);
    const b = rig.emu.truePose();
    expect(Math.hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm)).toBeLessThan(1);
  });
});
