// The recording's layout (web/src/recording/format.ts, shared with core-rs/sim/src/record/format.rs):
// the Foxglove schemas committed in core-rs/sim/recording/ are @foxglove/schemas' own, the frame
// conversion puts heading 90° along Foxglove's +y, grids flip rows and pool 10 mm cells, and
// `#/replay?file=` takes only a plain recording name.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { PoseInFrame, Log, Grid, CompressedImage } from '@foxglove/schemas/jsonschema';
import { fromBase64, gridMessage, parseTick, poseInFrame, tickPayload } from '../../web/src/recording/format';
import { replayFileOf } from '../../web/src/app/replay-request';

const committed = (name: string): unknown => JSON.parse(readFileSync(new URL(`../../core-rs/sim/recording/${name}.json`, import.meta.url), 'utf8'));

describe('recording format', () => {
  it('the committed Foxglove schemas are the ones @foxglove/schemas publishes', () => {
    expect(committed('foxglove.PoseInFrame')).toEqual(PoseInFrame);
    expect(committed('foxglove.Log')).toEqual(Log);
    expect(committed('foxglove.Grid')).toEqual(Grid);
    expect(committed('foxglove.CompressedImage')).toEqual(CompressedImage);
  });

  it('a tick payload keeps both times to the last bit', () => {
    const now = 1234.5678901234567;
    expect(parseTick(tickPayload(now, null))).toEqual({ nowMs: now, wallMs: null });
    expect(parseTick(tickPayload(now, 1.7e12 + 0.1))).toEqual({ nowMs: now, wallMs: 1.7e12 + 0.1 });
    expect(parseTick(new Uint8Array(15))).toBeNull();
  });

  it('heading 90° (up the screen) is +y in Foxglove, and y flips sign', () => {
    const v = poseInFrame(0n, { x_mm: 1000, y_mm: 2000, heading_deg: 90 }) as { pose: { position: { y: number }; orientation: { z: number; w: number } } };
    expect(2 * Math.atan2(v.pose.orientation.z, v.pose.orientation.w)).toBeCloseTo(Math.PI / 2, 12);
    expect(v.pose.position.y).toBe(-2);
  });

  it('a grid lists our top row last (y up) and pools 10 mm cells to 50 mm keeping the most', () => {
    const g = gridMessage(0n, { tag: 'EXPL', cell_mm: 100, channels: 1, side: 2, tiles: [{ col: 0, row: 0, cells: Uint8Array.of(1, 2, 3, 0) }] }) as { data: string; column_count: number; pose: { position: { y: number } } };
    expect([...fromBase64(g.data)]).toEqual([3, 0, 1, 2]);
    expect(g.pose.position.y).toBeCloseTo(-0.2, 12);
    const cells = new Uint8Array(100);
    cells[3 * 10 + 7] = 200;
    cells[8 * 10 + 1] = 9;
    const p = gridMessage(0n, { tag: 'EXPL', cell_mm: 10, channels: 1, side: 10, tiles: [{ col: 0, row: 0, cells }] }) as { data: string; column_count: number; cell_size: { x: number } };
    expect(p.column_count).toBe(2);
    expect(p.cell_size.x).toBeCloseTo(0.05, 12);
    expect([...fromBase64(p.data)]).toEqual([9, 0, 0, 200]);
  });

  it('#/replay?file= takes a plain .mcap name and nothing else', () => {
    expect(replayFileOf('#/replay?file=demo.mcap')).toBe('demo.mcap');
    expect(replayFileOf('#/interface?map=x')).toBeNull();
    for (const bad of ['../secret.mcap', 'https://evil.example/x.mcap', 'demo.png', '']) {
      expect(() => replayFileOf(`#/replay?file=${encodeURIComponent(bad)}`)).toThrow(/must be the name of a recording/);
    }
  });
});
