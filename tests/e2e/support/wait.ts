// Waiting for what matters instead of sleeping: a condition in the page, a number of drawn frames, or a
// span of the Core's own time (its sensor frames, one per 15 ms of the robot's clock). Timeouts are
// generous so a slow machine only makes a test slower, never red; a fast one never passes by luck.
import type { Page } from 'playwright-core';

/** How long any wait may take before the test fails. */
export const WAIT_MS = 30_000;

/** Waits until `fn` (run in the page) returns something truthy. */
export async function until<A>(page: Page, fn: (arg: A) => unknown, arg?: A, timeout = WAIT_MS): Promise<void> {
  await page.waitForFunction(fn as (arg: unknown) => unknown, arg, { timeout });
}

/** Polls `get` (run in Node) until `ok` holds for its value, and returns that value. */
export async function poll<T>(get: () => Promise<T>, ok: (v: T) => boolean, timeout = WAIT_MS, what = 'condition'): Promise<T> {
  const end = Date.now() + timeout;
  for (;;) {
    const v = await get();
    if (ok(v)) return v;
    if (Date.now() > end) throw new Error(`timed out after ${timeout} ms waiting for ${what}; last value ${JSON.stringify(v)}`);
    await new Promise((r) => setTimeout(r, 25)); // the polling interval, not a wait for anything
  }
}

/** Waits for `n` animation frames of the page, so everything the page draws per frame has been drawn. */
export async function frames(page: Page, n = 2): Promise<void> {
  await page.evaluate(
    (k) =>
      new Promise<void>((resolve) => {
        const step = (): void => {
          if (--k <= 0) resolve();
          else requestAnimationFrame(step);
        };
        requestAnimationFrame(step);
      }),
    n,
  );
}

/** The Core's count of sensor frames received (one per 15 ms of the robot's time), as the page shows it. */
export async function coreFrames(page: Page): Promise<number> {
  return page.evaluate(() => ((window as any).__emss?.snapshot()?.frames as number | undefined) ?? 0);
}

/** Waits until `ms` of the robot's time has passed, counted in the Core's sensor frames (15 ms each):
 * the clock to judge "nothing happens for a while" by, however slowly this machine runs the page. */
export async function coreTime(page: Page, ms: number): Promise<void> {
  const start = await coreFrames(page);
  const need = Math.ceil(ms / 15);
  await until(page, ([s, n]) => (((window as any).__emss?.snapshot()?.frames as number) ?? 0) - s >= n, [start, need] as [number, number]);
}

/** Waits until the emulated robot stands still: both commanded wheel speeds 0 and the true pose unchanged
 * over 100 ms of the robot's time. */
export async function robotStopped(page: Page): Promise<void> {
  await until(page, () => {
    const s = (window as any).__emss?.snapshot();
    return s && s.wheels.left_mm_s === 0 && s.wheels.right_mm_s === 0;
  });
  const end = Date.now() + WAIT_MS;
  while (Date.now() < end) {
    const a = await page.evaluate(() => (window as any).__emss.truth());
    await coreTime(page, 100);
    const b = await page.evaluate(() => (window as any).__emss.truth());
    if (Math.hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm) < 0.5) return;
  }
  throw new Error(`the robot did not come to rest within ${WAIT_MS} ms`);
}
