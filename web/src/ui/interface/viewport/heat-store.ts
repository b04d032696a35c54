// The page's copy of the core's heat map. The core worker sends only tiles changed since the version we
// hold; each is kept as a small canvas (drawn one by one when zoomed in, where few are visible), and also
// copied into one atlas canvas at one pixel per cell (drawn with a single drawImage when zoomed out, where
// hundreds of per-tile draws would cost far more than the pixels they cover).
import type { HeatTiles } from '../../../core/types';

export interface HeatTileImage {
  col: number;
  row: number;
  canvas: HTMLCanvasElement | OffscreenCanvas;
}

type AnyCanvas = HTMLCanvasElement | OffscreenCanvas;
type Ctx2D = CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D;

/** The atlas stops growing beyond this many pixels a side (then zoomed-out views draw tile by tile). */
export const ATLAS_MAX_PX = 4096;

export interface Atlas {
  canvas: AnyCanvas;
  /** Tile column and row of the atlas's top-left corner. */
  col0: number;
  row0: number;
  cols: number;
  rows: number;
}

export class HeatStore {
  version = 0;
  cell_mm = 0;
  tile_cells = 0;
  readonly tiles = new Map<string, HeatTileImage>();
  atlas: Atlas | null = null;
  private atlasFull = false;

  constructor(private readonly makeCanvas: (w: number, h: number) => AnyCanvas) {}

  clear(): void {
    this.tiles.clear();
    this.version = 0;
    this.atlas = null;
    this.atlasFull = false;
  }

  apply(update: HeatTiles): void {
    if (update.cell_mm !== this.cell_mm || update.tile_cells !== this.tile_cells) {
      this.clear();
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
      const data = new ImageData(n, n);
      data.data.set(t.rgba);
      (img.canvas.getContext('2d') as Ctx2D).putImageData(data, 0, 0);
      this.toAtlas(t.col, t.row, data);
    }
    this.version = update.version;
  }

  get tile_mm(): number {
    return this.cell_mm * this.tile_cells;
  }

  private toAtlas(col: number, row: number, data: ImageData): void {
    if (this.atlasFull) return;
    const a = this.atlas;
    if (!a || col < a.col0 || row < a.row0 || col >= a.col0 + a.cols || row >= a.row0 + a.rows) {
      if (!this.growAtlas(col, row)) return;
    }
    const b = this.atlas!;
    (b.canvas.getContext('2d') as Ctx2D).putImageData(data, (col - b.col0) * this.tile_cells, (row - b.row0) * this.tile_cells);
  }

  /** Re-allocate the atlas to cover (col, row) too, with slack on the side that grew so a moving robot rarely triggers this. */
  private growAtlas(col: number, row: number): boolean {
    const a = this.atlas;
    const slack = 4;
    let c0: number, r0: number, c1: number, r1: number;
    if (!a) {
      [c0, r0, c1, r1] = [col - slack, row - slack, col + 1 + slack, row + 1 + slack];
    } else {
      c0 = col < a.col0 ? col - slack : a.col0;
      r0 = row < a.row0 ? row - slack : a.row0;
      c1 = col >= a.col0 + a.cols ? col + 1 + slack : a.col0 + a.cols;
      r1 = row >= a.row0 + a.rows ? row + 1 + slack : a.row0 + a.rows;
    }
    const [col0, row0, cols, rows] = [c0, r0, c1 - c0, r1 - r0];
    if (cols * this.tile_cells > ATLAS_MAX_PX || rows * this.tile_cells > ATLAS_MAX_PX) {
      this.atlasFull = true; // a floor this large is drawn per tile; correct, only slower when zoomed out
      this.atlas = null;
      return false;
    }
    const canvas = this.makeCanvas(cols * this.tile_cells, rows * this.tile_cells);
    if (a) {
      (canvas.getContext('2d') as Ctx2D).drawImage(a.canvas, (a.col0 - col0) * this.tile_cells, (a.row0 - row0) * this.tile_cells);
    }
    this.atlas = { canvas, col0, row0, cols, rows };
    return true;
  }
}
