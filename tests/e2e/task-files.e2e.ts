// Task files, as a person uses them: queue two tasks from the Task Editor's form (not started) and put
// two nav points down with the Nav Point tool, Save tasks (the download is checked), clear both, Load
// the file back (the same queue, the same points); a file with bad fields is refused naming each one,
// and nothing changes.
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { until } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

const tasks = (a: AppPage) => a.page.evaluate(() => (window as any).__emssEditors.tasks() as { name: string; state: string }[]);
const navPoints = (a: AppPage) => a.page.evaluate(() => (window as any).__emssEditors.navPoints() as [number, number][]);

describe('task files', () => {
  it('saves the queue and the nav points, loads them back, and refuses a bad file by field', async () => {
    app = await openApp('#/interface?map=turtlebot3_world');
    const { page } = app;
    await until(page, () => (window as any).__emss?.link() === 'connected' && !!(window as any).__emss.snapshot()?.pose);
    await until(page, () => (window as any).__emssEditors?.ready());
    await page.locator('input[aria-label="Start the queue on add"]').uncheck();
    await page.selectOption('#task-kind', 'test-move');
    await page.fill('#task-editor input[data-param="size_mm"]', '700');
    await page.click('#task-add');
    await page.selectOption('#task-kind', 'discovery');
    await page.fill('#task-editor input[data-param="max_s"]', '30');
    await page.click('#task-add');
    await until(page, () => (window as any).__emssEditors.tasks().length === 2);
    // Two nav points with the viewport's tool.
    await page.click('[data-viewport="1"] button[data-tool="nav"]');
    const box = (await page.locator('[data-viewport="1"] canvas').boundingBox())!;
    await page.mouse.click(box.x + box.width * 0.45, box.y + box.height * 0.5);
    await page.mouse.click(box.x + box.width * 0.55, box.y + box.height * 0.45);
    const points = await navPoints(app);
    expect(points).toHaveLength(2);

    const dl = page.waitForEvent('download');
    await page.click('#tasks-save');
    const download = await dl;
    expect(download.suggestedFilename()).toMatch(/^emss-tasks-\d{8}-\d{6}\.json$/);
    const path = await download.path();
    const file = JSON.parse(readFileSync(path, 'utf8'));
    expect(file.format).toBe('emss-tasks');
    expect(file.version).toBe(1);
    expect(file.tasks).toEqual([{ name: 'test-move', params: { pattern: 'square', size_mm: '700' } }, { name: 'discovery', params: { max_s: '30' } }]);
    expect(file.nav_points_mm).toEqual(points);

    await page.click('#tasks-clear');
    await page.click('[data-viewport="1"] [data-tool="clear-points"]');
    await until(page, () => (window as any).__emssEditors.tasks().length === 0 && (window as any).__emssEditors.navPoints().length === 0);

    await page.setInputFiles('#task-file-input', path);
    await until(page, () => (window as any).__emssEditors.tasks().length === 2);
    expect((await tasks(app)).map((t) => [t.name, t.state])).toEqual([['test-move', 'Waiting'], ['discovery', 'Waiting']]);
    expect(await navPoints(app)).toEqual(points);
    expect(await page.textContent('#task-status')).toContain('loaded 2 nav point(s) and queued 2 task(s)');

    // A bad file: every bad field named, nothing loaded.
    const bad = join(tmpdir(), `emss-bad-tasks-${process.pid}.json`);
    writeFileSync(bad, JSON.stringify({ ...file, version: 3, tasks: [{ name: 'test-move', params: { size_mm: '99999' } }, { name: 'fly' }], nav_points_mm: [[1]] }));
    await page.setInputFiles('#task-file-input', bad);
    await until(page, () => document.querySelector('#task-status')?.getAttribute('data-error') === 'true');
    const msg = (await page.textContent('#task-status'))!;
    console.log(msg);
    expect(msg).toContain('version is 3; allowed 1');
    expect(msg).toMatch(/tasks\[0\] \(test-move\): .*size_mm.*99999/);
    expect(msg).toMatch(/tasks\[1\] \(fly\): .*fly/);
    expect(msg).toContain('nav_points_mm[0] is [1]');
    expect(msg).toContain('Nothing was loaded.');
    expect(await tasks(app)).toHaveLength(2);
    expect(await navPoints(app)).toEqual(points);
    expect(app.errors).toEqual([]);
  });
});
