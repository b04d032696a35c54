// The robots emss speaks to (issue 15): the original iRobot Create (OI v2) and the Create 2 (Roomba 600).
// The Core's model table (core-rs/oi/src/model.rs) is the truth; this copy is what the page needs before any
// WebAssembly is loaded (the Connect dialog, the port's baud), and tests/unit/robot-models.test.ts checks it
// against the wasm `robot_models_json()`.

export type RobotModel = 'create' | 'create2';

export interface RobotModelInfo {
  name: RobotModel;
  label: string;
  /** The robot's baud rate after power-on (8N1). */
  baud: number;
  /** The Core's stream frame on this model, header and checksum included, bytes. */
  stream_frame_bytes: number;
}

export const ROBOT_MODELS: readonly RobotModelInfo[] = [
  { name: 'create', label: 'iRobot Create', baud: 57600, stream_frame_bytes: 56 },
  { name: 'create2', label: 'iRobot Create 2', baud: 115200, stream_frame_bytes: 77 },
];

export const DEFAULT_ROBOT_MODEL: RobotModel = 'create';

export function robotModel(name: string | null | undefined): RobotModelInfo {
  return ROBOT_MODELS.find((m) => m.name === name) ?? ROBOT_MODELS[0]!;
}

/** Bytes arrive but no valid frame at this model's baud: what to check, naming the model and the other one. */
export function noFramesMessage(name: RobotModel): string {
  const m = robotModel(name);
  const other = ROBOT_MODELS.find((x) => x.name !== m.name)!;
  return (
    `Bytes arrive but no valid frame at ${m.baud} baud — this looks like the wrong baud or the wrong model. ` +
    `You chose the ${m.label} (${m.baud} baud); if the robot is an ${other.label}, choose it at Connect (${other.baud} baud). ` +
    `Otherwise check that the port is the robot's USB serial adapter; switching the robot off and on resets its baud rate to ${m.baud}.`
  );
}
