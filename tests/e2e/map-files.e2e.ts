// Maps out and in, as a person does it: pick a ROS map_server floor plan (YAML + PGM) in the file
// input, connect the emulator on it, drive and turn a little with the keyboard, export the robot map
// from the viewport's right-click menu and check the two downloaded files — the YAML's fields, the
// PGM's header and shades, and its walls read back the map_server way (y up from the lower-left
// corner) lying where the floor plan has them. A YAML naming a missing image is refused by name.
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Download } from 'playwright-core';
import { decode as decodePng } from 'fast-png';
import { afterEach, describe, expect, it } from 'vitest';
import { openApp, type AppPage } from './support/browser';
import { coreTime, robotStopped, until, WAIT_MS } from './support/wait';

let app: AppPage | null = null;
afterEach(async () => {
  await app?.close();
  app = null;
});

// An L-shaped room, 2.4 m × 2.0 m at 20 mm/px, 60 mm walls, the top-right 1.0 m × 1.0 m solid.
const W_PX = 120, H_PX = 100, MM_PER_PX = 20;
const wall = (x: number, y: number): boolean =>
  x >= 0 && y >= 0 && x < 2400 && y < 2000 && (x < 60 || y < 60 || x > 2340 || y > 1940 || (x > 1400 && y < 1000));

function lRoomFiles(): { dir: string; yaml: string; pgm: string } {
  const dir = mkdtempSync(join(tmpdir(), 'emss-map-files-'));
  const head = Buffer.from(`P5\n# the L room\n${W_PX} ${H_PX}\n255\n`, 'latin1');
  const px = Buffer.alloc(W_PX * H_PX);
  for (let r = 0; r < H_PX; r++) for (let c = 0; c < W_PX; c++) px[r * W_PX + c] = wall((c + 0.5) * MM_PER_PX, (r + 0.5) * MM_PER_PX) ? 0 : 254;
  const pgm = join(dir, 'l_room.pgm');
  writeFileSync(pgm, Buffer.concat([head, px]));
  const yaml = join(dir, 'l_room.yaml');
  writeFileSync(yaml, 'image: l_room.pgm\nresolution: 0.02\norigin: [-3.0, -1.5, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n');
  return { dir, yaml, pgm };
}

async function bytesOf(d: Download): Promise<Buffer> {
  const path = await d.path();
  return readFileSync(path);
}

describe('map files', () => {
  it('imports a PGM + YAML floor plan, drives on it, exports the robot map as map_server files with the walls in place', async () => {
    app = await openApp('#/interface?autoconnect=0');
    const { page } = app;
    const files = lRoomFiles();
    await page.setInputFiles('#floor-plan-files', [files.yaml, files.pgm]);
    await until(page, () => document.querySelector('#floor-plan-status')?.textContent?.includes('used at the next Connect'));
    expect(await page.textContent('#floor-plan-status')).toContain('l_room.yaml + l_room.pgm (map_server, 120×100 px at 20 mm/px)');
    await page.click('#connect');
    await until(page, () => (window as any).__emss?.link() === 'connected' && !!(window as any).__emss.truth());
    expect(await page.evaluate(() => (window as any).__emss.history() as string)).toContain('Emulator on l_room (120×100 px at 20 mm/px)');
    const start = await page.evaluate(() => (window as any).__emss.truth());
    expect(wall(start.x_mm, start.y_mm)).toBe(false);
    expect(start.x_mm > 1400 && start.y_mm < 1000).toBe(false); // not inside the L's solid corner

    // Turn on the spot (the IR ray sweeps the walls), then a little forward, with the keyboard.
    await page.locator('[data-viewport="1"] canvas').click();
    await page.keyboard.down('ArrowLeft');
    await coreTime(page, 6000);
    await page.keyboard.up('ArrowLeft');
    await page.keyboard.down('ArrowUp');
    await coreTime(page, 1500);
    await page.keyboard.up('ArrowUp');
    await robotStopped(page);
    await until(page, () => (window as any).__emss.exploration().known_cells > 50);

    // The robot map's context: a right click on the viewport, then PGM + YAML → two downloads.
    const downloads: Download[] = [];
    page.on('download', (d) => downloads.push(d));
    await page.locator('[data-viewport="1"] canvas').click({ button: 'right' });
    await page.locator('#map-context-menu [data-action="export-robot-map-pgm"]').click();
    await until(page, () => (window as any).__emss.history().includes('Robot map exported'));
    const end = Date.now() + WAIT_MS;
    while (downloads.length < 2 && Date.now() < end) await page.waitForEvent('download', { timeout: WAIT_MS }).catch(() => null);
    const yamlDl = downloads.find((d) => d.suggestedFilename().endsWith('.yaml'))!;
    const pgmDl = downloads.find((d) => d.suggestedFilename().endsWith('.pgm'))!;
    expect(yamlDl && pgmDl).toBeTruthy();
    const yaml = (await bytesOf(yamlDl)).toString('utf8');
    const meta = Object.fromEntries(yaml.trim().split('\n').map((l) => [l.slice(0, l.indexOf(':')), l.slice(l.indexOf(':') + 1).trim()]));
    expect(meta.image).toBe(pgmDl.suggestedFilename());
    expect(meta.mode).toBe('trinary');
    expect(Number(meta.resolution)).toBeGreaterThan(0);
    expect(meta.negate).toBe('0');
    expect(Number(meta.occupied_thresh)).toBe(0.65);
    expect(Number(meta.free_thresh)).toBe(0.196);
    const origin = JSON.parse(meta.origin) as number[];
    expect(origin).toHaveLength(3);
    const pgm = await bytesOf(pgmDl);
    const header = pgm.subarray(0, 40).toString('latin1').split('\n').filter((l) => !l.startsWith('#'));
    expect(header[0]).toBe('P5');
    const [w, h] = header[1]!.split(' ').map(Number) as [number, number];
    expect(header[2]).toBe('255');
    const px = pgm.subarray(pgm.length - w * h);
    expect([...new Set(px)].every((v) => v === 0 || v === 205 || v === 254)).toBe(true); // map_saver's three shades
    expect([...px].filter((v) => v === 254).length).toBeGreaterThan(20); // free floor seen
    // Every black pixel, placed the map_server way and flipped back to our y-down floor frame
    // (the robot's frame is the floor's at the start): within one cell of a wall of the L.
    const res_mm = Number(meta.resolution) * 1000;
    let occupied = 0, near = 0;
    for (let r = 0; r < h; r++) {
      for (let c = 0; c < w; c++) {
        if (px[r * w + c] !== 0) continue;
        occupied++;
        const X = origin[0]! + (c + 0.5) * Number(meta.resolution), Y = origin[1]! + (h - r - 0.5) * Number(meta.resolution);
        const x = X * 1000, y = -Y * 1000;
        let hit = false;
        for (let dx = -res_mm; dx <= res_mm && !hit; dx += 10) for (let dy = -res_mm; dy <= res_mm && !hit; dy += 10) hit = wall(x + dx, y + dy);
        if (hit) near++;
      }
    }
    console.log(`robot map ${w}×${h} px at ${res_mm} mm: ${occupied} occupied, ${near} within a cell of the L's walls`);
    expect(occupied).toBeGreaterThan(5);
    expect(near / occupied).toBeGreaterThanOrEqual(0.9);

    // The robot map as PNG from the Maps box: greyscale, the PGM's shades pixel for pixel.
    const pngDl = page.waitForEvent('download');
    await page.click('#export-robot-map-png');
    const grey = decodePng(await bytesOf(await pngDl));
    expect([grey.width, grey.height, grey.channels]).toEqual([w, h, 1]);
    expect(Buffer.from(grey.data as Uint8Array).equals(Buffer.from(px))).toBe(true);

    // The heat map from the Maps box: a PNG.
    const heat = page.waitForEvent('download');
    await page.click('#export-heat-map-png');
    const heatPng = await bytesOf(await heat);
    expect([...heatPng.subarray(1, 4)]).toEqual([80, 78, 71]);
    await app.screenshot('map-files-exported');
    expect(app.errors).toEqual([]);
  });

  it('refuses a YAML whose image is missing, naming it; the pair dropped onto the viewports is taken', async () => {
    app = await openApp('#/interface?autoconnect=0');
    const { page } = app;
    const files = lRoomFiles();
    await page.setInputFiles('#floor-plan-files', [files.yaml]);
    await until(page, () => document.querySelector('#floor-plan-status')?.getAttribute('data-error') === 'true');
    const msg = await page.textContent('#floor-plan-status');
    expect(msg).toContain('l_room.yaml: the map YAML names the image "l_room.pgm", which is not among the files given (none)');
    expect(msg).toContain('The map stays');
    expect(await page.evaluate(() => (window as any).__emss.history() as string)).toContain('which is not among the files given');
    // The same files dropped onto the viewports, YAML and image together, are taken.
    const yaml = readFileSync(files.yaml, 'latin1');
    const pgm = [...readFileSync(files.pgm)];
    const dt = await page.evaluateHandle(([y, p]) => {
      const t = new DataTransfer();
      t.items.add(new File([y], 'l_room.yaml', { type: 'application/yaml' }));
      t.items.add(new File([new Uint8Array(p)], 'l_room.pgm'));
      return t;
    }, [yaml, pgm] as [string, number[]]);
    await page.dispatchEvent('.views', 'dragover', { dataTransfer: dt });
    await page.dispatchEvent('.views', 'drop', { dataTransfer: dt });
    await until(page, () => document.querySelector('#floor-plan-status')?.textContent?.includes('used at the next Connect'));
    await page.click('#connect');
    await until(page, () => (window as any).__emss?.link() === 'connected');
    expect(await page.evaluate(() => (window as any).__emss.plan())).toBe('l_room');
    expect(app.errors).toEqual([]);
  });
});
