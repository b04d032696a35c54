// Loads the real WASM core in Node for integration tests (the build `npm start` serves). Node's
// fetch cannot read file: URLs, so the bytes are handed to initSync instead of the browser path.
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Wasm } from '../../web/src/core/load';

const GENERATED = fileURLToPath(new URL('../../web/src/core/generated/', import.meta.url));

let wasm: Wasm | null = null;

/** The initialised core module (one instance per test file's worker). */
export async function loadWasmInNode(): Promise<Wasm> {
  if (wasm) return wasm;
  const glue = `${GENERATED}emss_core.js`;
  if (!existsSync(glue)) throw new Error(`${glue} is missing: run \`node web/scripts/prepare.mjs\` (npm test does) first`);
  const mod: Wasm = await import(/* @vite-ignore */ glue);
  mod.initSync({ module: readFileSync(`${GENERATED}emss_core_bg.wasm`) });
  wasm = mod;
  return mod;
}
