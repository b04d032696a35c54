// The Create 2 in a real Chromium (issue 15): the Connect dialog's Robot choice is remembered across a
// reload, the emulator becomes a Create 2 and the Core speaks to it as one, and over (fake) WebSerial the
// port is opened at 115200 baud; bytes with no valid frame say "wrong baud or wrong model".
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { openWithFakeSerialPort } from './support/fake-serial';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

/**
 * A fake `navigator.serial` (page and core worker, as interface.e2e.ts does) whose port opens only at
 * 115200 baud — any other rate fails as a port that cannot be opened would — and then sends noise
 * that never forms a valid frame, as a robot at another baud rate looks.
 */
function openWithNoisySerial(): Promise<AppPage> {
  return openWithFakeSerialPort(`
    if (o.baudRate !== 115200) throw new DOMException('opened at ' + o.baudRate + ', not 115200', 'NetworkError');
    let timer = null;
    this.readable = new ReadableStream({
      start(c) { timer = setInterval(() => c.enqueue(new Uint8Array([0x55, 0xAA, 0x13, 0xFE, 0x01, 0x80])), 15); },
      cancel() { clearInterval(timer); },
    });
    this.writable = new WritableStream({ write() {} });
  `, 0x6015);
}

describe('the Create 2 on the Interface page', () => {
  it('Robot: Create 2 is remembered, the emulator is a Create 2 and the Core speaks to it as one', async () => {
    app = await openApp('#/interface?autoconnect=0');
    const { page } = app;
    await page.waitForSelector('#robot-model');
    expect(await page.inputValue('#robot-model')).toBe('create');
    await page.selectOption('#robot-model', 'create2');
    await page.reload();
    await page.waitForSelector('#robot-model');
    expect(await page.inputValue('#robot-model')).toBe('create2');
    await page.selectOption('select[aria-label="Transport"]', 'serial');
    expect(await page.textContent('#serial-baud')).toContain('115200 baud');
    await page.selectOption('select[aria-label="Transport"]', 'emulator');
    await page.click('#connect');
    await page.waitForFunction(() => (window as any).__emss?.snapshot()?.frames > 10, undefined, { timeout: 30_000 });
    expect(await page.textContent('#link-status')).toContain('an emulated iRobot Create 2');
    const snap = await page.evaluate(() => (window as any).__emss.snapshot());
    expect(snap.model).toBe('create2');
    expect(snap.model_mismatch).toBeNull();
    expect(Object.keys(snap.sensors)).toEqual(expect.arrayContaining(['left_encoder_counts', 'light_bump_center_left_signal', 'ir_byte_left']));
    expect(Object.keys(snap.sensors)).not.toContain('distance_mm');
    await page.click('#tab-serial');
    await page.waitForFunction(() => /% of 115200 baud in/.test(document.body.textContent ?? ''), undefined, { timeout: 10_000 });
    await app.screenshot('create2-emulator');
    expect(app.errors).toEqual([]);
  });

  it('over WebSerial the port opens at 115200, and noise without a frame says wrong baud or wrong model', async () => {
    app = await openWithNoisySerial();
    const { page } = app;
    await page.waitForSelector('#robot-model');
    await page.selectOption('#robot-model', 'create2');
    await page.selectOption('select[aria-label="Transport"]', 'serial');
    await page.click('#connect');
    await page.waitForFunction(() => document.querySelector('#link-status')?.getAttribute('data-state') === 'error', undefined, { timeout: 30_000 });
    const text = (await page.textContent('#link-status'))!;
    expect(text).toContain('wrong baud or the wrong model');
    expect(text).toContain('You chose the iRobot Create 2 (115200 baud)');
    expect(text).toContain('iRobot Create, choose it at Connect (57600 baud)');
    await app.screenshot('create2-serial-wrong-baud');
  });
});
