import { describe, expect, it } from 'vitest';
import { CoreLoop, NO_ANSWER_MS } from '../../web/src/runtime/core-loop';
import type { CoreLike } from '../../web/src/core/robot';
import type { FromCore } from '../../web/src/runtime/messages';
import { WebSerialTransport } from '../../web/src/transport/webserial';
import { STOP_BYTES } from '../../web/src/transport/transport';
import { FakePort, streamFrame, tick } from './webserial-fake';
import { ManualClock, ScriptedCore } from './loop-fixtures';

async function setup() {
  const port = new FakePort();
  const core = new ScriptedCore();
  const clock = new ManualClock();
  const posted: FromCore[] = [];
  const loop = new CoreLoop(core, new WebSerialTransport(port), clock, (m) => posted.push(m));
  await loop.start();
  await tick();
  return { port, core, clock, posted, loop };
}

describe('the core worker loop', () => {
  it('writes the start-up sequence first and goes connected on the first valid frame, not the first byte', async () => {
    const { port, core, posted, loop } = await setup();
    expect(port.writtenBytes()).toEqual([128, 131, 148, 2, 19, 20]);
    expect(loop.linkState).toBe('connecting');
    const f = streamFrame([19, 0, 0, 20, 0, 0]);
    port.send(f.slice(0, 4)); // bytes, but not yet a frame
    await tick();
    expect(loop.linkState).toBe('connecting');
    port.send(f.slice(4));
    await tick();
    expect(core.fed).toEqual(f);
    expect(loop.linkState).toBe('connected');
    expect(posted.map((m) => m.type === 'link' && m.state)).toEqual(['connecting', 'connected']);
    await loop.stop();
  });

  it('advances the core on each chunk of sensor bytes and writes what it says', async () => {
    const { port, core, loop } = await setup();
    loop.command((c) => c.setJoystick(0, 1));
    port.send(streamFrame([7, 0]));
    await tick();
    const n = core.ticks.length;
    port.send(streamFrame([7, 0]));
    await tick();
    expect(core.ticks.length).toBe(n + 1);
    expect(port.writtenBytes().slice(-5)).toEqual([145, 0, 200, 0, 200]);
    await loop.stop();
  });

  it("gives each chunk of bytes the loop clock's time it arrived at", async () => {
    const { port, core, clock, loop } = await setup();
    clock.advance(40);
    port.send(streamFrame([7, 0]));
    await tick();
    clock.advance(15);
    port.send(streamFrame([7, 0]));
    await tick();
    expect(core.arrivals).toEqual([clock.now() - 15, clock.now()]);
    await loop.stop();
  });

  it('an emergency stop goes out at once, not on the next frame', async () => {
    const { port, loop } = await setup();
    loop.command((c) => c.setJoystick(0, 1));
    port.send(streamFrame([7, 0]));
    await tick();
    const before = port.written.length;
    loop.command((c) => c.emergencyStop());
    await tick();
    expect(port.written.length).toBe(before + 1);
    expect(port.writtenBytes().slice(-5)).toEqual([145, 0, 0, 0, 0]);
    await loop.stop();
  });

  it('ticks the core from the timer when frames stop, so the core watchdog can act', async () => {
    const { port, core, clock, loop } = await setup();
    port.send(streamFrame([7, 0]));
    await tick();
    const n = core.ticks.length;
    clock.advance(300);
    expect(core.ticks.length).toBeGreaterThanOrEqual(n + 5);
    await loop.stop();
  });

  it(`a robot that says nothing within ${NO_ANSWER_MS} ms gives the power/cable message`, async () => {
    const { clock, posted, loop } = await setup();
    clock.advance(NO_ANSWER_MS - 60);
    expect(loop.linkState).toBe('connecting');
    clock.advance(100);
    expect(loop.linkState).toBe('error');
    const last = posted.at(-1)!;
    expect(last).toMatchObject({ type: 'link', state: 'error', kind: 'no-answer' });
    expect(last.type === 'link' && last.message).toMatch(/power.*cable/);
  });

  it('the cable pulled mid-run ends in "disconnected" with the message', async () => {
    const { port, posted, loop } = await setup();
    port.send(streamFrame([7, 0]));
    await tick();
    port.pull();
    await tick(250);
    expect(loop.linkState).toBe('disconnected');
    expect(posted.at(-1)).toMatchObject({ type: 'link', state: 'disconnected' });
  });

  it('a core that throws still sends the robot a stop and reports the failure', async () => {
    const { port, core, posted, loop } = await setup();
    port.send(streamFrame([7, 0]));
    await tick();
    core.throwOnTick = true;
    port.send(streamFrame([7, 0]));
    await tick();
    expect(port.writtenBytes().slice(-5)).toEqual([...STOP_BYTES]);
    expect(posted.at(-1)).toMatchObject({ type: 'link', state: 'error', kind: 'failed' });
    await loop.stop();
  });

  it('frames carry the serial traffic since the previous frame, and totals', async () => {
    const { port, loop } = await setup();
    port.send([1, 2, 3]);
    await tick();
    const f1 = loop.frame(0);
    expect([...f1.serial.rx]).toEqual([1, 2, 3]);
    expect(f1.serial.tx_total).toBeGreaterThanOrEqual(6);
    port.send([4]);
    await tick();
    const f2 = loop.frame(0);
    expect([...f2.serial.rx]).toEqual([4]);
    expect(f2.serial.rx_total).toBe(4);
    expect(f2.snapshot).not.toBeNull();
    await loop.stop();
  });

  it('frames carry the robot map tiles since the version the page asked for, and none without one', async () => {
    const { port, core, loop } = await setup();
    const asked: number[] = [];
    const rgba = new Uint8ClampedArray(2 * 2 * 4).fill(7);
    (core as ScriptedCore & Pick<CoreLike, 'explorationTilesSince'>).explorationTilesSince = (v: number) => {
      asked.push(v);
      return { version: v + 3, cell_mm: 100, tile_cells: 2, known_cells: 4, tiles: [{ col: -1, row: 2, rgba }] };
    };
    port.send([1]);
    await tick();
    expect(loop.frame(0).exploration).toBeNull(); // a page that does not ask gets nothing
    const f = loop.frame(0, 5);
    expect(asked).toEqual([5]);
    expect(f.exploration).toMatchObject({ version: 8, known_cells: 4, tiles: [{ col: -1, row: 2 }] });
    expect([...f.exploration!.tiles[0]!.rgba]).toEqual([...rgba]);
    await loop.stop();
  });
});
