// Fault injection in the running page (issue 10): each fault that could leave a real Create obeying
// its last command ends in a stop, and the test checks it was the right mechanism that stopped it (a
// latched E-STOP, or the page letting go, not the Core's 300 ms dead-man catching a forgotten
// control). Times to stop are counted in the Core's sensor frames (15 ms of the robot's clock each)
// and printed for docs/RELIABILITY.md; they are figures, not assertions (timing is never asserted).
import { afterEach, describe, expect, it } from 'vitest';
import type { AppPage } from './support/browser';
import { openConnected } from './support/app';
import { coreFrames, until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/** The Interface connected, with the speed ramps off so a stop shows in the very next frames. */
async function openWithoutRamps(): Promise<AppPage> {
  const a = await openConnected('#/interface?map=aws_small_house');
  for (const label of ['Acceleration', 'Deceleration']) {
    const input = a.page.locator(`input[aria-label^="${label}"]`);
    await input.fill('0');
    await input.dispatchEvent('change');
  }
  return a;
}

async function driveWithKey(a: AppPage): Promise<void> {
  await a.page.locator('[data-viewport="1"] canvas').click();
  await a.page.keyboard.down('ArrowUp');
  await until(a.page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100);
}

/** Core frames from now until the commanded wheels are both zero. */
async function framesUntilStopped(a: AppPage, from: number): Promise<number> {
  await until(a.page, () => {
    const w = (window as any).__emss.snapshot()?.wheels;
    return w && w.left_mm_s === 0 && w.right_mm_s === 0;
  });
  return (await coreFrames(a.page)) - from;
}

function report(fault: string, frames: number): void {
  console.log(`fault "${fault}": stopped within ${frames} Core frames (≤ ${frames * 15} ms of robot time after the page saw it)`);
}

describe('faults in the page stop the robot', () => {
  it('Escape stops the robot while the user is typing in a field', async () => {
    app = await openWithoutRamps();
    await driveWithKey(app);
    const field = app.page.locator('input[aria-label^="Acceleration"]');
    await field.focus();
    const t0 = await coreFrames(app.page);
    await app.page.keyboard.press('Escape');
    await until(app.page, () => (window as any).__emss.snapshot()?.emergency_stop === true);
    // The user's stop, not a wall the robot ran into meanwhile.
    expect(await app.page.evaluate(() => (window as any).__emss.snapshot().emergency_stop_reason)).toMatch(/by the user/);
    const n = await framesUntilStopped(app, t0);
    await app.page.keyboard.up('ArrowUp');
    report('Escape in a text field', n);
    expect(app.errors).toEqual([]);
  });

  it("a popped-out viewport's own E-STOP button stops the robot", async () => {
    app = await openWithoutRamps();
    const [popup] = await Promise.all([app.context.waitForEvent('page'), app.page.click('[data-viewport="1"] button:has-text("Pop out")')]);
    await popup.waitForSelector('.popout-estop');
    await app.page.evaluate(() => (window as any).__emss.drive(0, 1));
    await until(app.page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100);
    const t0 = await coreFrames(app.page);
    await popup.click('.popout-estop');
    await until(app.page, () => (window as any).__emss.snapshot()?.emergency_stop === true);
    // The user's stop, not a wall the robot ran into meanwhile.
    expect(await app.page.evaluate(() => (window as any).__emss.snapshot().emergency_stop_reason)).toMatch(/by the user/);
    const n = await framesUntilStopped(app, t0);
    report('E-STOP in a pop-out', n);
    expect(app.errors).toEqual([]);
  });

  it('a hidden tab with a key held: the driver lets go at once', async () => {
    app = await openWithoutRamps();
    await driveWithKey(app);
    const t0 = await coreFrames(app.page);
    await app.page.evaluate(() => {
      Object.defineProperty(document, 'hidden', { value: true, configurable: true });
      document.dispatchEvent(new Event('visibilitychange'));
    });
    const n = await framesUntilStopped(app, t0);
    await app.page.keyboard.up('ArrowUp');
    report('tab hidden with a key held', n);
    // The page let go (a zero yoke), not the Core's dead-man catching a control nobody repeated.
    expect(await app.page.evaluate(() => (window as any).__emss.history())).not.toMatch(/joystick silent/);
    expect(app.errors).toEqual([]);
  });

  it('a page that stops repeating a held control (stalled, or a lost message): the Core dead-man stops the robot', async () => {
    app = await openWithoutRamps();
    // One joystick message and no repeat, as if the page had frozen right after sending it.
    await app.page.evaluate(() => (window as any).__emss.drive(0, 1));
    await until(app.page, () => ((window as any).__emss.snapshot()?.wheels.left_mm_s ?? 0) > 100);
    const t0 = await coreFrames(app.page);
    const n = await framesUntilStopped(app, t0);
    report('no repeat of a held control (Core dead-man, 300 ms)', n);
    expect(await app.page.evaluate(() => (window as any).__emss.snapshot().emergency_stop)).toBe(false); // not latched: the next touch drives
    const log = await app.page.evaluate(() => (window as any).__emss.history());
    expect(log).toMatch(/joystick silent for \d+ ms/);
    expect(app.errors).toEqual([]);
  });

  it('leaving the page (pagehide) while driving sends the stop', async () => {
    app = await openWithoutRamps();
    await driveWithKey(app);
    const t0 = await coreFrames(app.page);
    await app.page.evaluate(() => window.dispatchEvent(new PageTransitionEvent('pagehide')));
    await until(app.page, () => (window as any).__emss.snapshot()?.emergency_stop === true);
    // The user's stop, not a wall the robot ran into meanwhile.
    expect(await app.page.evaluate(() => (window as any).__emss.snapshot().emergency_stop_reason)).toMatch(/by the user/);
    const n = await framesUntilStopped(app, t0);
    await app.page.keyboard.up('ArrowUp');
    report('pagehide while driving', n);
    expect(app.errors).toEqual([]);
  });
});
