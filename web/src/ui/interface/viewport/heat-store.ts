// The page's copy of the core's heat map, kept as one small canvas per tile: the core worker sends only
// tiles changed since the version we hold, and drawing a tile is one drawImage.
import type { HeatTiles } from '../../../runtime/core-api';

export interface HeatTileImage {
  col: number;
  row: number;
  canvas: HTMLCanvasElement | OffscreenCanvas;
}

export class HeatStore {
  version = 0;
  cell_mm = 0;
  tile_cells = 0;
  readonly tiles = new Map<string, HeatTileImage>();

  constructor(private readonly makeCanvas: (w: number, h: number) => HTMLCanvasElement | OffscreenCanvas) {}

  clear(): void {
    this.tiles.clear();
    this.version = 0;
  }

  apply(update: HeatTiles): void {
    if (update.cell_mm !== this.cell_mm || update.tile_cells !== this.tile_cells) {
      this.tiles.clear();
      this.cell_mm = update.cell_mm;
      this.tile_cells = update.tile_cells;
    }
    const n = update.tile_cells;
    for (const t of update.tiles) {
      const key = `${t.col},${t.row}`;
      let img = this.tiles.get(key);
      if (!img) {
        img = { col: t.col, row: t.row, canvas: this.makeCanvas(n, n) };
        this.tiles.set(key, img);
      }
      const ctx = img.canvas.getContext('2d') as CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D;
      const data = new ImageData(n, n);
      data.data.set(t.rgba);
      ctx.putImageData(data, 0, 0);
    }
    this.version = update.version;
  }

  get tile_mm(): number {
    return this.cell_mm * this.tile_cells;
  }
}
