// The limits of a floor-plan PNG, read from the one table the Rust emulator also compiles in
// (core-rs/emulator/map-limits.json, `include_str!` in physical.rs), and the page's check of a PNG's
// 24-byte header against them, before the browser decodes anything.
import limitsJson from '../../../../core-rs/emulator/map-limits.json?raw';

export interface MapLimits {
  max_side_px: number;
  max_pixels: number;
  mm_per_px_min: number;
  mm_per_px_max: number;
  max_file_bytes: number;
}

export const MAP_LIMITS: MapLimits = parseLimits(limitsJson);

function parseLimits(text: string): MapLimits {
  const raw = JSON.parse(text) as Record<string, unknown>;
  const out: Record<string, number> = {};
  for (const k of ['max_side_px', 'max_pixels', 'mm_per_px_min', 'mm_per_px_max', 'max_file_bytes'] as const) {
    const v = raw[k];
    if (typeof v !== 'number' || !(v > 0)) throw new Error(`map-limits.json: ${k} must be a positive number, not ${String(v)}`);
    out[k] = v;
  }
  return out as unknown as MapLimits;
}

const SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];

/** How many bytes of a file `pngHeaderSize` needs. */
export const PNG_HEADER_BYTES = 24;

/**
 * Width and height from a PNG's signature and IHDR chunk (the first 24 bytes), checked against the
 * limits; `fileBytes` is the whole file's size. Throws a message naming the value and the limit.
 */
export function pngHeaderSize(name: string, head: Uint8Array, fileBytes: number, limits: MapLimits = MAP_LIMITS): { width_px: number; height_px: number } {
  if (fileBytes > limits.max_file_bytes) {
    throw new Error(`${name} is ${fileBytes} bytes; a map PNG may have at most ${limits.max_file_bytes} bytes (${mib(limits.max_file_bytes)})`);
  }
  if (head.length < PNG_HEADER_BYTES || SIGNATURE.some((b, i) => head[i] !== b)) {
    throw new Error(`${name} is not a PNG: the file does not start with the PNG signature`);
  }
  const dv = new DataView(head.buffer, head.byteOffset, head.byteLength);
  const type = String.fromCharCode(head[12]!, head[13]!, head[14]!, head[15]!);
  if (dv.getUint32(8) !== 13 || type !== 'IHDR') throw new Error(`${name} is a malformed PNG: its first chunk is not a 13-byte IHDR header`);
  const width_px = dv.getUint32(16);
  const height_px = dv.getUint32(20);
  if (width_px === 0 || height_px === 0) throw new Error(`${name} is ${width_px}×${height_px} px; width and height must be at least 1 px`);
  if (width_px > limits.max_side_px || height_px > limits.max_side_px || width_px * height_px > limits.max_pixels) {
    throw new Error(
      `${name} is ${width_px}×${height_px} px (from its PNG header); allowed up to ${limits.max_side_px} px a side and ` +
        `${limits.max_pixels} px in all (${(limits.max_pixels / 1e6).toFixed(1)} megapixels). The map was not loaded.`,
    );
  }
  return { width_px, height_px };
}

/** The scale check, with the table's range. */
export function checkScale(mm_per_px: number, limits: MapLimits = MAP_LIMITS): void {
  if (!(Number.isFinite(mm_per_px) && mm_per_px >= limits.mm_per_px_min && mm_per_px <= limits.mm_per_px_max)) {
    throw new Error(`map scale ${mm_per_px} mm per pixel is outside the allowed range [${limits.mm_per_px_min}, ${limits.mm_per_px_max}]`);
  }
}

/** Reads the first bytes of a blob and checks its header (no decoding). */
export async function checkPngBlob(name: string, blob: Blob, limits: MapLimits = MAP_LIMITS): Promise<{ width_px: number; height_px: number }> {
  if (blob.size > limits.max_file_bytes) return pngHeaderSize(name, new Uint8Array(0), blob.size, limits);
  const head = new Uint8Array(await blob.slice(0, PNG_HEADER_BYTES).arrayBuffer());
  return pngHeaderSize(name, head, blob.size, limits);
}

function mib(n: number): string {
  return `${(n / (1024 * 1024)).toFixed(0)} MiB`;
}
