// The page's driver against the Core's dead-man: a held control is repeated well inside 300 ms, and
// hiding the tab or losing focus sends a zero yoke at once (a hidden tab gets no animation frames).
import { describe, expect, it } from 'vitest';
import { Driver, RESEND_MS } from '../../web/src/ui/interface/drive/driver';
import type { JoystickWidget } from '../../web/src/ui/interface/drive/joystick';
import type { Yokes } from '../../web/src/ui/interface/drive/yoke';

const DEADMAN_MS = 300; // MANUAL_DEADMAN_MS in core-rs/engine/src/brain/mod.rs

function rig() {
  const win = new EventTarget() as EventTarget & { document: EventTarget & { hidden: boolean }; navigator: object };
  win.document = Object.assign(new EventTarget(), { hidden: false });
  win.navigator = {};
  const stick = { target: { x: 0, y: 0 }, exclusive: false, show: () => {}, release() { this.target = { x: 0, y: 0 }; } };
  const sent: Array<[number, Yokes]> = [];
  let now = 0;
  const driver = new Driver(win as unknown as Window, stick as unknown as JoystickWidget, {
    yokes: (y) => sent.push([now, { ...y }]),
    emergencyStop: () => {},
  });
  const key = (type: 'keydown' | 'keyup', code: string) => {
    const e = new Event(type) as Event & { code: string };
    e.code = code;
    win.dispatchEvent(e);
  };
  const frames = (ms: number) => {
    for (const end = now + ms; now < end; ) {
      now += 16;
      driver.step(now);
    }
  };
  return { win, driver, sent, key, frames };
}

describe('driver and the core dead-man', () => {
  it('repeats a held key at least every RESEND_MS, well inside the dead-man time', () => {
    const { sent, key, frames } = rig();
    key('keydown', 'ArrowUp');
    frames(2000);
    const times = sent.map(([t]) => t);
    const gaps = times.slice(1).map((t, i) => t - times[i]);
    expect(RESEND_MS).toBeLessThan(DEADMAN_MS / 2);
    expect(Math.max(...gaps)).toBeLessThanOrEqual(RESEND_MS + 16);
    expect(sent.at(-1)![1].y).toBe(1);
  });

  it('sends a zero yoke at once when the tab is hidden with a key held', () => {
    const { win, sent, key, frames } = rig();
    key('keydown', 'ArrowUp');
    frames(500);
    expect(sent.at(-1)![1].y).toBeGreaterThan(0);
    win.document.hidden = true;
    win.document.dispatchEvent(new Event('visibilitychange'));
    expect(sent.at(-1)![1]).toEqual({ x: 0, y: 0 });
  });

  it('sends a zero yoke at once when the window loses focus, and forgets the key', () => {
    const { win, sent, key, frames } = rig();
    key('keydown', 'KeyW');
    frames(300);
    win.dispatchEvent(new Event('blur'));
    expect(sent.at(-1)![1]).toEqual({ x: 0, y: 0 });
    frames(300);
    expect(sent.at(-1)![1]).toEqual({ x: 0, y: 0 });
  });
});
