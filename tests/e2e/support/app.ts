// Opening the Interface the way every test that drives the robot needs it: connected to the emulated
// Create, with the Core's first pose in hand, so a test starts from a robot that answers.
import { openApp, type AppPage, type OpenOptions } from './browser';
import { WAIT_MS, until } from './wait';

/** A pose as the page's hooks report it (the Core's snapshot, the emulator's truth, a Home Base). */
export interface Pose {
  x_mm: number;
  y_mm: number;
  heading_deg: number;
}

export interface ConnectOptions extends OpenOptions {
  /** Also wait for the emulator's ground truth (tests that check where the robot really is). */
  truth?: boolean;
  /** Also wait for the Task and Settings editors (tests that queue tasks or change settings). */
  editors?: boolean;
}

/** Opens `route`, then waits until the link is connected and the Core has reported a pose. */
export async function openConnected(route = '#/interface', options: ConnectOptions = {}): Promise<AppPage> {
  const { truth = false, editors = false, ...open } = options;
  const a = await openApp(route, open);
  await until(a.page, () => (window as any).__emss?.link() === 'connected');
  await until(a.page, () => !!(window as any).__emss.snapshot()?.pose);
  if (truth) await until(a.page, () => !!(window as any).__emss.truth());
  if (editors) {
    await until(a.page, () => (window as any).__emssEditors?.ready());
    await a.page.waitForSelector('#task-editor', { timeout: WAIT_MS });
  }
  return a;
}
