// Shared helpers for the project's own scripts: run a command, find the repo, read versions.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { homedir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const CORE = join(ROOT, 'core-rs');
export const TOOLS = join(ROOT, '.tools');
export const GENERATED = join(ROOT, 'web', 'src', 'core', 'generated');
export const WASM_TARGET = 'wasm32-unknown-unknown';

export function log(step, msg) {
  console.log(`\x1b[36m[emss ${step}]\x1b[0m ${msg}`);
}

/** Runs a command with inherited output; throws with the command line on failure. */
export function run(cmd, args, opts = {}) {
  const r = spawnSync(cmd, args, { stdio: 'inherit', cwd: ROOT, ...opts });
  if (r.error) throw new Error(`${cmd} could not start: ${r.error.message}`);
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} failed with exit code ${r.status}`);
}

/** Runs a command and returns its stdout, or null when it cannot run or fails. */
export function capture(cmd, args, opts = {}) {
  const r = spawnSync(cmd, args, { encoding: 'utf8', cwd: ROOT, ...opts });
  if (r.error || r.status !== 0) return null;
  return r.stdout;
}

/** The exact wasm-bindgen crate version that Cargo.lock pins; the CLI must match it. */
export function lockedWasmBindgenVersion() {
  const lock = readFileSync(join(CORE, 'Cargo.lock'), 'utf8');
  const m = lock.match(/name = "wasm-bindgen"\nversion = "([^"]+)"/);
  if (!m) throw new Error('core-rs/Cargo.lock names no wasm-bindgen version');
  return m[1];
}

const WASM_BINDGEN_EXE = process.platform === 'win32' ? 'wasm-bindgen.exe' : 'wasm-bindgen';

/**
 * Where the wasm-bindgen CLI of `version` is installed for this user, shared by every clone on the
 * machine: compiling the CLI is most of a first start (about 10 minutes on two cores), so a second
 * clone must not pay for it again. `EMSS_TOOLS_CACHE` moves it; otherwise the XDG cache directory.
 */
export function userToolsRoot(version) {
  const cache = process.env.EMSS_TOOLS_CACHE
    ?? join(process.env.XDG_CACHE_HOME ?? join(homedir(), '.cache'), 'emss');
  return join(cache, `wasm-bindgen-${version}`);
}

/** The wasm-bindgen CLI for `version`: a clone-local `.tools/` one (older clones) or the user's. */
export function wasmBindgenBin(version = lockedWasmBindgenVersion()) {
  const local = join(TOOLS, 'bin', WASM_BINDGEN_EXE);
  if (existsSync(local) && wasmBindgenVersion(local) === version) return local;
  return join(userToolsRoot(version), 'bin', WASM_BINDGEN_EXE);
}

/** The version a wasm-bindgen binary reports, or null when it cannot run. */
export function wasmBindgenVersion(bin) {
  return capture(bin, ['--version'])?.trim().split(/\s+/)[1] ?? null;
}

/**
 * Optimises a wasm-bindgen output with wasm-opt from the npm `binaryen` package (never a distro's
 * older binaryen, which breaks wasm-bindgen's externref table). No `--all-features`: that lets
 * binaryen use proposals browsers do not ship yet (it emitted "compact imports" that Chromium
 * rejects); the features come from the module's own target_features section instead.
 */
export const WASM_OPT_ARGS = ['-O3'];

export function optimiseWasm(input, output) {
  run(join(ROOT, 'node_modules', '.bin', process.platform === 'win32' ? 'wasm-opt.cmd' : 'wasm-opt'), [...WASM_OPT_ARGS, input, '-o', output]);
}

/** The Chromium for the e2e tests: CHROME_PATH when set (and then only it), else a system one, or null. */
export function chromePath() {
  if (process.env.CHROME_PATH) return existsSync(process.env.CHROME_PATH) ? process.env.CHROME_PATH : null;
  const candidates = ['/usr/bin/chromium', '/usr/bin/chromium-browser', '/usr/bin/google-chrome'];
  return candidates.find((p) => existsSync(p)) ?? null;
}

/**
 * A Chromium for the e2e tests and the browser benchmarks, installed when the machine has none: as
 * root with apt (Debian's `chromium`, as `.ci/run` does), else Playwright's own build (`playwright-core
 * install chromium`, into ~/.cache/ms-playwright). A CHROME_PATH that does not exist is not replaced:
 * the user asked for that one. Returns the path, or null with the reasons logged.
 */
export function ensureChromium() {
  const found = chromePath();
  if (found || process.env.CHROME_PATH) return found;
  if (process.getuid?.() === 0 && capture('sh', ['-c', 'command -v apt-get']) !== null) {
    log('chromium', 'no Chromium on this machine: installing Debian\'s chromium with apt-get');
    const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
    try {
      run('apt-get', ['update', '-qq'], { env });
      run('apt-get', ['install', '-y', '-qq', 'chromium'], { env });
    } catch (e) {
      console.error(`[emss chromium] apt-get could not install chromium: ${e.message}`);
    }
    const installed = chromePath();
    if (installed) return installed;
  }
  log('chromium', 'installing Playwright\'s Chromium (npx playwright-core install chromium)');
  try {
    run('npx', ['playwright-core', 'install', 'chromium']);
  } catch (e) {
    console.error(`[emss chromium] Playwright's Chromium could not be installed: ${e.message}`);
    return null;
  }
  const path = capture('node', ['-e', "import('playwright-core').then((m) => console.log(m.chromium.executablePath()))"])?.trim();
  return path && existsSync(path) ? path : null;
}
