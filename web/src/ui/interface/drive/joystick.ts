// The on-screen joystick (report 5.3.8.2): pointer and touch through Pointer Events, springs back to the
// centre on release. It reports target yokes; the Driver applies acceleration and deceleration.
import { yokesFromOffset, type Yokes } from './yoke';
import { hIn } from '../../dom';

export class JoystickWidget {
  readonly root: HTMLElement;
  exclusive = false;
  target: Yokes = { x: 0, y: 0 };
  private readonly knob: HTMLElement;
  private pointer: number | null = null;
  private shown: Yokes = { x: 0, y: 0 };

  constructor(doc: Document, private readonly size_px = 160) {
    this.root = hIn(doc, 'div');
    this.root.className = 'joystick';
    this.root.style.width = this.root.style.height = `${size_px}px`;
    this.root.style.touchAction = 'none';
    this.root.setAttribute('role', 'slider');
    this.root.setAttribute('aria-label', 'Joystick: drag up to drive forward, sideways to turn');
    this.knob = hIn(doc, 'div');
    this.knob.className = 'joystick-knob';
    this.root.append(this.knob);
    this.root.addEventListener('pointerdown', (e) => {
      this.pointer = e.pointerId;
      this.root.setPointerCapture(e.pointerId);
      this.move(e);
    });
    this.root.addEventListener('pointermove', (e) => {
      if (e.pointerId === this.pointer) this.move(e);
    });
    const release = (e: PointerEvent): void => {
      if (e.pointerId !== this.pointer) return;
      this.pointer = null;
      this.target = { x: 0, y: 0 }; // spring back
    };
    this.root.addEventListener('pointerup', release);
    this.root.addEventListener('pointercancel', release);
    this.root.addEventListener('lostpointercapture', release);
  }

  /** Springs back to the centre (the window lost focus or the tab was hidden). */
  release(): void {
    this.pointer = null;
    this.target = { x: 0, y: 0 };
  }

  get held(): boolean {
    return this.pointer !== null;
  }

  /** Show where the (ramped) yokes are, which is what the robot gets. */
  show(y: Yokes): void {
    if (y.x === this.shown.x && y.y === this.shown.y) return;
    this.shown = y;
    const r = this.size_px / 2 - 18;
    this.knob.style.transform = `translate(${y.x * r}px, ${-y.y * r}px)`;
  }

  private move(e: PointerEvent): void {
    const rect = this.root.getBoundingClientRect();
    const dx = e.clientX - (rect.left + rect.width / 2);
    const dy = e.clientY - (rect.top + rect.height / 2);
    this.target = yokesFromOffset(dx, dy, rect.width / 2 - 18, this.exclusive);
  }
}
