// zstd for MCAP chunks in the browser and in Node: @bokuweb/zstd-wasm (the zstd C library as
// WebAssembly). MCAP readers (Foxglove, the mcap CLI and libraries) read zstd and lz4 chunks only, and
// the browser's CompressionStream offers neither.
import { compress, decompress, init } from '@bokuweb/zstd-wasm';

let ready: Promise<void> | null = null;

/** Loads the codec once; every call below needs it. */
export function zstdReady(): Promise<void> {
  ready ??= init();
  return ready;
}

export function zstdCompress(data: Uint8Array): Uint8Array {
  return compress(data, 3);
}

export function zstdDecompress(data: Uint8Array, size: bigint): Uint8Array {
  const out = decompress(data, { defaultHeapSize: Math.max(1, Number(size)) });
  if (out.length !== Number(size)) throw new Error(`a zstd chunk gave ${out.length} bytes, its header says ${size}`);
  return out;
}
