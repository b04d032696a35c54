// `npm run build` ships the core through wasm-opt. An optimiser flag once made binaryen emit a
// proposal browsers reject ("compact imports"): the optimised module must still compile in V8 and
// give the same numbers as the unoptimised one. It is also the module `npm run build` ships, so its
// size is checked here: at most 415 kB gzipped (docs/BENCHMARKS.md, "Size of the core").
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it } from 'vitest';
import type { Wasm } from '../../web/src/core/load';
import { optimiseWasm } from '../../web/scripts/toolchain.mjs';

const GENERATED = fileURLToPath(new URL('../../web/src/core/generated/', import.meta.url));
const dir = mkdtempSync(join(tmpdir(), 'emss-wasm-opt-'));
/** The production `.wasm`'s budget, gzip -9 (what a server sends). */
const MAX_GZIPPED_BYTES = 415_000;
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('the wasm-opt build of the core', () => {
  it('compiles in V8 and answers the golden spline values', { timeout: 120_000 }, async () => {
    const out = join(dir, 'opt.wasm');
    optimiseWasm(join(GENERATED, 'emss_core_bg.wasm'), out);
    const bytes = readFileSync(out);
    await expect(WebAssembly.compile(bytes)).resolves.toBeInstanceOf(WebAssembly.Module);
    // This file's own module instance of the glue (Vitest isolates test files), fed the optimised bytes.
    const glue: Wasm = await import(/* @vite-ignore */ `${GENERATED}emss_core.js`);
    glue.initSync({ module: bytes });
    const s = Array.from(glue.spline_sample(new Float64Array([0, 1, 0, 1]), 'natural', 2));
    [0, 0.75, 1, 0.5, 0, 0.25, 1].forEach((v, i) => expect(s[i]).toBeCloseTo(v, 12));
    const gzipped = gzipSync(bytes, { level: 9 }).length;
    expect(gzipped, `the production core is ${bytes.length} B, ${gzipped} B gzipped: over the ${MAX_GZIPPED_BYTES} B budget`).toBeLessThanOrEqual(MAX_GZIPPED_BYTES);
  });
});
