import { beforeAll, describe, expect, it } from 'vitest';
import { ATLAS_MAX_PX, HeatStore } from '../../web/src/ui/interface/viewport/heat-store';

// Node has no canvas: a recording stand-in that keeps real pixels, so placement is checked by content.
class FakeCanvas {
  px: Uint8ClampedArray;
  constructor(
    readonly width: number,
    readonly height: number,
  ) {
    this.px = new Uint8ClampedArray(width * height * 4);
  }
  getContext(): unknown {
    return {
      putImageData: (d: { width: number; height: number; data: Uint8ClampedArray }, x: number, y: number) => this.blit(d.data, d.width, d.height, x, y),
      drawImage: (src: FakeCanvas, x: number, y: number) => this.blit(src.px, src.width, src.height, x, y),
    };
  }
  private blit(data: Uint8ClampedArray, w: number, h: number, x: number, y: number): void {
    for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) {
      const tx = x + c;
      const ty = y + r;
      if (tx < 0 || ty < 0 || tx >= this.width || ty >= this.height) continue;
      for (let k = 0; k < 4; k++) this.px[(ty * this.width + tx) * 4 + k] = data[(r * w + c) * 4 + k]!;
    }
  }
  at(x: number, y: number): number[] {
    return [...this.px.subarray((y * this.width + x) * 4, (y * this.width + x) * 4 + 4)];
  }
}

beforeAll(() => {
  (globalThis as Record<string, unknown>).ImageData ??= class {
    data: Uint8ClampedArray;
    constructor(
      readonly width: number,
      readonly height: number,
    ) {
      this.data = new Uint8ClampedArray(width * height * 4);
    }
  };
});

const N = 4; // small tiles keep the test readable
function tile(col: number, row: number, v: number) {
  const rgba = new Uint8ClampedArray(N * N * 4);
  for (let i = 0; i < N * N; i++) rgba.set([v, col & 255, row & 255, 255], i * 4);
  return { col, row, rgba };
}

describe('heat store', () => {
  it('puts every tile in its own canvas and at its place in the atlas, also after the atlas grows', () => {
    const store = new HeatStore((w, h) => new FakeCanvas(w, h) as unknown as HTMLCanvasElement);
    store.apply({ version: 1, cell_mm: 10, tile_cells: N, tiles: [tile(0, 0, 10)] });
    store.apply({ version: 2, cell_mm: 10, tile_cells: N, tiles: [tile(12, 3, 20), tile(-7, -2, 30)] }); // both force growth
    store.apply({ version: 3, cell_mm: 10, tile_cells: N, tiles: [tile(0, 0, 40)] }); // an update in place
    expect(store.version).toBe(3);
    expect(store.tiles.size).toBe(3);
    const a = store.atlas!;
    const canvas = a.canvas as unknown as FakeCanvas;
    const pixel = (col: number, row: number): number[] => canvas.at((col - a.col0) * N + 1, (row - a.row0) * N + 2);
    expect(pixel(0, 0)).toEqual([40, 0, 0, 255]);
    expect(pixel(12, 3)).toEqual([20, 12, 3, 255]);
    expect(pixel(-7, -2)).toEqual([30, (-7) & 255, (-2) & 255, 255]);
    expect(pixel(5, 2)[3]).toBe(0); // inside the atlas but never painted: transparent
    expect((store.tiles.get('12,3')!.canvas as unknown as FakeCanvas).at(0, 0)).toEqual([20, 12, 3, 255]);
  });

  it('a different cell size starts over; a floor beyond the atlas limit falls back to per-tile drawing', () => {
    const store = new HeatStore((w, h) => new FakeCanvas(w, h) as unknown as HTMLCanvasElement);
    store.apply({ version: 1, cell_mm: 10, tile_cells: N, tiles: [tile(0, 0, 1)] });
    store.apply({ version: 1, cell_mm: 20, tile_cells: N, tiles: [tile(1, 1, 2)] });
    expect([...store.tiles.keys()]).toEqual(['1,1']);
    const far = ATLAS_MAX_PX / N + 10;
    store.apply({ version: 2, cell_mm: 20, tile_cells: N, tiles: [tile(far, 0, 3)] });
    expect(store.atlas).toBeNull();
    expect(store.tiles.size).toBe(2);
  });
});
