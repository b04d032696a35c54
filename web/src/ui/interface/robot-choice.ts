// The Connect dialog's robot choice (issue 15): the original iRobot Create or the Create 2, remembered in
// localStorage. It decides the baud the serial port is opened at, the model the Core speaks and, for the
// emulator, which robot is emulated.
import { h, labelled, select } from '../dom';
import { DEFAULT_ROBOT_MODEL, ROBOT_MODELS, robotModel, type RobotModel, type RobotModelInfo } from '../../core/models';

export const ROBOT_MODEL_STORAGE_KEY = 'emss.robot_model';

export class RobotChoice {
  readonly select = select(ROBOT_MODELS.map((m) => [m.name, m.label] as [string, string]), 'Robot');
  /** The serial options' line: the chosen model's baud. */
  readonly baudLine = h('div', { class: 'row', id: 'serial-baud' });
  readonly row = h('div', { class: 'row' }, labelled('Robot ', this.select));

  constructor(private readonly storage: Storage | null = globalThis.localStorage ?? null) {
    this.select.id = 'robot-model';
    let saved: string | null = null;
    try {
      saved = this.storage?.getItem(ROBOT_MODEL_STORAGE_KEY) ?? null;
    } catch {
      saved = null; // storage blocked: the default, not remembered
    }
    this.select.value = robotModel(saved ?? DEFAULT_ROBOT_MODEL).name;
    this.select.addEventListener('change', () => {
      try {
        this.storage?.setItem(ROBOT_MODEL_STORAGE_KEY, this.select.value);
      } catch {
        // remembered for this page only
      }
      this.show();
    });
    this.show();
  }

  get model(): RobotModel {
    return this.info.name;
  }

  get info(): RobotModelInfo {
    return robotModel(this.select.value);
  }

  private show(): void {
    this.baudLine.textContent = `${this.info.baud} baud, 8N1 (${this.info.label})`;
  }
}
