// Floor plans for the integration tests, as the emulator's RGBA (alpha 255 = wall).

/** A square room `size_px` on a side with walls `wall_px` thick; `extra(r, c)` adds walls inside. */
export function squareRoomRgba(size_px: number, wall_px = 5, extra: (r: number, c: number) => boolean = () => false): Uint8Array {
  const rgba = new Uint8Array(size_px * size_px * 4);
  for (let r = 0; r < size_px; r++) {
    for (let c = 0; c < size_px; c++) {
      const wall = r < wall_px || c < wall_px || r >= size_px - wall_px || c >= size_px - wall_px || extra(r, c);
      if (wall) rgba[(r * size_px + c) * 4 + 3] = 255;
    }
  }
  return rgba;
}
