// Loads the WASM core exactly once per JS realm (page or worker) and says clearly when it cannot.
//
// The wasm-bindgen glue is imported dynamically so that a missing build (no `generated/` folder)
// surfaces here as a CoreLoadError the page can show, not as a module-graph failure that leaves a
// blank screen.

/** The wasm-bindgen module namespace: every exported function and class of the core. */
export type Wasm = typeof import('./generated/emss_core.js');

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
