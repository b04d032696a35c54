// The Create 2 through the real WASM: the page's model table against the Core's, an emulated Create 2
// driven by a Create 2 Core (encoder odometry, its own stream), and a Create Core that is told by the
// Create 2's frames which robot it is really talking to (issue 15).
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, emulatorFrom } from '../../web/src/core/robot';
import { ROBOT_MODELS, noFramesMessage, type RobotModel } from '../../web/src/core/models';
import { squareRoomRgba } from '../support/rooms';

const MM_PER_PX = 20;
const SIZE_PX = 200;
const START = { x_mm: 1000, y_mm: 2000, heading_deg: 0 };

const room = (): Uint8Array => squareRoomRgba(SIZE_PX);

let wasm: Wasm;
beforeAll(async () => {
  wasm = await loadWasmInNode();
});

function pair(coreModel: RobotModel, robotModel: RobotModel) {
  const emu = emulatorFrom(wasm, { rgba: room(), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: 3, noise: false, model: robotModel });
  const core = coreFrom(wasm, { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: true, model: coreModel }, START);
  emu.write(core.startupBytes());
  let t = 0;
  const run = (ms: number): void => {
    for (let done = 0; done < ms; done += 15) {
      t += 15;
      core.onSerialBytes(emu.advance(15));
      emu.write(core.tick(t));
    }
  };
  return { emu, core, run };
}

describe('the Create 2 through the WASM core and emulator', () => {
  it('the page knows each model as the Core does (name, label, baud, stream frame length)', () => {
    const fromCore = JSON.parse((wasm as unknown as { robot_models_json(): string }).robot_models_json()) as unknown[];
    expect(ROBOT_MODELS).toEqual(fromCore);
  });

  it('a Create 2 Core drives an emulated Create 2 and tracks it from the encoder counts', () => {
    const { emu, core, run } = pair('create2', 'create2');
    run(300);
    const s = core.snapshot();
    expect(s.model).toBe('create2');
    expect(s.frames).toBeGreaterThan(10);
    expect(s.model_mismatch).toBeNull();
    expect(s.sensors).toHaveProperty('left_encoder_counts');
    expect(s.sensors).not.toHaveProperty('distance_mm'); // 19 is not streamed on the Create 2
    core.blockMove(500, 200);
    run(4000);
    const truth = emu.truePose();
    const tracked = core.snapshot().pose;
    expect(truth.x_mm - START.x_mm).toBeGreaterThan(450);
    expect(Math.abs(tracked.x_mm - truth.x_mm)).toBeLessThan(3);
    expect(Math.abs(tracked.y_mm - truth.y_mm)).toBeLessThan(3);
    emu.free();
    core.free();
  });

  it('a Create Core talking to a Create 2 streaming its own layout says which model it looks like', () => {
    // This Core was told the robot is a Create and asked for the Create's stream; the robot then gets
    // a Create 2 session's stream request too (another program on the port, or one left running: a
    // robot obeys the last 148 until told otherwise), so its frames have the Create 2's layout.
    const { emu, core } = pair('create', 'create2');
    const c2 = coreFrom(wasm, { controller: 'emss', tracker: 'arc', fullMode: false, model: 'create2' }, START);
    emu.write(c2.startupBytes());
    c2.free();
    const early = emu.advance(60);
    core.onSerialBytes(early);
    const s = core.snapshot();
    expect(s.frames).toBe(0);
    expect(s.model_mismatch).toContain('iRobot Create 2');
    expect(s.model_mismatch).toContain('115200');
    emu.free();
    core.free();
  });

  it('the no-frames message names the chosen model, its baud and the other model', () => {
    expect(noFramesMessage('create2')).toContain('wrong baud or the wrong model');
    expect(noFramesMessage('create2')).toContain('115200');
    expect(noFramesMessage('create')).toContain('if the robot is an iRobot Create 2, choose it at Connect (115200 baud)');
  });
});
