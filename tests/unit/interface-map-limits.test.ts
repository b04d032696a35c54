// The page's PNG header check (map-limits.ts) reads the same table as the Rust emulator and refuses a
// file from its first 24 bytes, naming the value and the limit.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { checkPngBlob, checkScale, MAP_LIMITS, pngHeaderSize } from '../../web/src/ui/interface/map-limits';

const PNG_SIG = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];

/** Signature + an IHDR claiming w×h (24 bytes + the rest of IHDR, no image data). */
export function headerClaiming(w: number, h: number, type = 'IHDR'): Uint8Array {
  const b = new Uint8Array(33);
  b.set(PNG_SIG, 0);
  const dv = new DataView(b.buffer);
  dv.setUint32(8, 13);
  for (let i = 0; i < 4; i++) b[12 + i] = type.charCodeAt(i);
  dv.setUint32(16, w);
  dv.setUint32(20, h);
  b[24] = 8;
  b[25] = 6;
  return b;
}

describe('map limits', () => {
  it('are the Rust emulator\'s table (core-rs/emulator/map-limits.json)', () => {
    const json = JSON.parse(readFileSync(new URL('../../core-rs/emulator/map-limits.json', import.meta.url), 'utf8'));
    expect(MAP_LIMITS).toEqual({
      max_side_px: json.max_side_px, max_pixels: json.max_pixels, mm_per_px_min: json.mm_per_px_min, mm_per_px_max: json.mm_per_px_max, max_file_bytes: json.max_file_bytes,
    });
    const rust = readFileSync(new URL('../../core-rs/emulator/src/physical.rs', import.meta.url), 'utf8');
    expect(rust).toContain('include_str!("../map-limits.json")');
  });

  it('read the size of a bundled map from its header', () => {
    const png = new Uint8Array(readFileSync(new URL('../../public/maps/aws_small_house.png', import.meta.url)));
    const { width_px, height_px } = pngHeaderSize('aws_small_house.png', png.subarray(0, 24), png.length);
    expect(width_px).toBeGreaterThan(10);
    expect(height_px).toBeGreaterThan(10);
  });

  it('refuse a header claiming 100000×100000 px, naming the size and the limits', async () => {
    const tiny = headerClaiming(100_000, 100_000);
    expect(() => pngHeaderSize('huge.png', tiny, tiny.length)).toThrow(
      new RegExp(`huge\\.png is 100000×100000 px .*${MAP_LIMITS.max_side_px} px a side and ${MAP_LIMITS.max_pixels} px in all`),
    );
    await expect(checkPngBlob('huge.png', new Blob([tiny.slice()]))).rejects.toThrow(/100000×100000/);
    expect(() => pngHeaderSize('a', headerClaiming(MAP_LIMITS.max_side_px + 1, 1), 33)).toThrow(/a side/);
    expect(() => pngHeaderSize('a', headerClaiming(4097, 4096), 33)).toThrow(/in all/);
    expect(pngHeaderSize('a', headerClaiming(4096, 4096), 33)).toEqual({ width_px: 4096, height_px: 4096 });
  });

  it('refuse malformed files and files beyond the byte limit', () => {
    expect(() => pngHeaderSize('x.gif', new TextEncoder().encode('GIF89a and some more bytes here'), 31)).toThrow(/not a PNG/);
    expect(() => pngHeaderSize('short.png', headerClaiming(10, 10).subarray(0, 20), 20)).toThrow(/not a PNG/);
    expect(() => pngHeaderSize('x.png', headerClaiming(10, 10, 'IDAT'), 33)).toThrow(/IHDR/);
    expect(() => pngHeaderSize('x.png', headerClaiming(0, 10), 33)).toThrow(/at least 1 px/);
    const n = MAP_LIMITS.max_file_bytes + 1;
    expect(() => pngHeaderSize('big.png', headerClaiming(10, 10), n)).toThrow(new RegExp(`${n} bytes.*at most ${MAP_LIMITS.max_file_bytes} bytes`));
  });

  it('check the scale against the same range', () => {
    expect(() => checkScale(0.05)).toThrow(/0\.05 mm per pixel .*\[0\.1, 1000\]/);
    expect(() => checkScale(20)).not.toThrow();
  });
});
