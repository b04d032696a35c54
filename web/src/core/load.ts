// The raw module: the only file that imports the wasm-bindgen output (core/generated/, built by
// web/scripts/prepare.mjs). It loads the WASM core exactly once per JS realm (page or worker), says
// clearly when it cannot, and re-exposes the generated classes' types as they are: the `.d.ts` that
// wasm-bindgen writes from the Rust signatures is the contract, nothing here re-declares it. The
// facades (robot.ts, spline-lab.ts, terrain-lab.ts, tasks.ts) take the module from here.
//
// The glue is imported dynamically so that a missing build (no `generated/` folder) surfaces here as a
// CoreLoadError the page can show, not as a module-graph failure that leaves a blank screen.

/** The wasm-bindgen module namespace: every exported function and class of the core. */
export type Wasm = typeof import('./generated/emss_core.js');

/** The generated classes and the tile objects, under the names the facades use. */
export type {
  Core as WasmCore,
  Emulator as WasmEmulator,
  SplineLab as WasmSplineLab,
  TerrainLab as WasmTerrainLab,
  TileBatch,
  ExplorationTileBatch,
} from './generated/emss_core.js';

export class CoreLoadError extends Error {
  constructor(message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = 'CoreLoadError';
  }
}

let loading: Promise<Wasm> | null = null;

/**
 * The initialised core. Every caller in this realm shares one instance (and one linear memory).
 * A failed load is not cached, so a later call (e.g. after the user fixed the build) retries.
 */
export function loadCore(): Promise<Wasm> {
  loading ??= instantiate().catch((error: unknown) => {
    loading = null;
    throw error;
  });
  return loading;
}

async function instantiate(): Promise<Wasm> {
  let glue: Wasm;
  try {
    glue = await import('./generated/emss_core.js');
  } catch (cause) {
    throw new CoreLoadError(
      `The emss core's JavaScript glue (web/src/core/generated/emss_core.js) could not be imported: ${describe(cause)}. ` +
        'It is produced by `node web/scripts/prepare.mjs`, which `npm start` runs.',
      { cause },
    );
  }
  try {
    // The glue resolves the .wasm next to itself (new URL(..., import.meta.url)); Vite serves and bundles it.
    await glue.default();
  } catch (cause) {
    throw new CoreLoadError(
      `The emss core (WebAssembly) failed to load: ${describe(cause)}. ` +
        'Check that this browser supports WebAssembly and that emss_core_bg.wasm is served; `npm start` rebuilds it.',
      { cause },
    );
  }
  return glue;
}

function describe(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

/** Parses JSON the core wrote from a Rust struct whose TypeScript declaration is `T` (core/rust-types/). */
export function fromCoreJson<T>(json: string): T {
  const value: T = JSON.parse(json);
  return value;
}
