// `npm test`: every test, in order, failing if any part fails.
//   1. cargo test (the Rust core)   2. build the core to WASM   3. tsc (types of web/ and tests/)
//   4. Vitest (TS units + the real WASM in Node)   5. e2e in headless Chromium
// A part that fails does not stop the later ones (one run shows every failure); the exit code does.
// `node web/scripts/test.mjs e2e vitest` (or `npm test -- e2e`) runs only the named parts:
// rust, prepare, typecheck, vitest, e2e.
import { join } from 'node:path';
import { existsSync } from 'node:fs';
import { ROOT, CORE, TOOLS, log, run, capture, ensureChromium } from './toolchain.mjs';

const KEYS = ['rust', 'prepare', 'typecheck', 'vitest', 'e2e'];
const only = process.argv.slice(2);
for (const k of only) {
  if (!KEYS.includes(k)) {
    console.error(`[emss test] unknown part '${k}'; the parts are: ${KEYS.join(', ')}`);
    process.exit(2);
  }
}

const parts = [];
function part(name, fn) {
  const key = KEYS.find((k) => name.startsWith(k === 'rust' ? 'rust' : k));
  if (only.length > 0 && !only.includes(key)) return;
  log('test', `── ${name} ──`);
  try {
    parts.push([name, fn() ?? 'passed']);
  } catch (e) {
    parts.push([name, `FAILED: ${e.message}`]);
  }
}

// The third-party Create 2 client test (core-rs/sim/tests/create2_clients.rs) drives the emulator with
// pycreate2 from PyPI; its venv lives in .tools/ so every clone makes its own. Without it the test is
// skipped, which the summary says.
const PYCREATE2_VENV = join(TOOLS, 'pycreate2-venv');
function pycreate2Ready() {
  const python = join(PYCREATE2_VENV, 'bin', 'python');
  return existsSync(python) && capture(python, ['-c', 'import pycreate2, serial']) !== null;
}
part('rust core (cargo test)', () => {
  if (!pycreate2Ready()) {
    log('test', `installing pycreate2 for the third-party client test into ${PYCREATE2_VENV}`);
    try {
      run('sh', [join(CORE, 'sim', 'scripts', 'pycreate2-venv.sh')], { env: { ...process.env, EMSS_PYCREATE2_VENV: PYCREATE2_VENV } });
    } catch (e) {
      console.error(`[emss test] pycreate2 could not be installed (${e.message}); its client test will be skipped`);
    }
  }
  run('cargo', ['test', '--manifest-path', join(CORE, 'Cargo.toml')], { env: { ...process.env, EMSS_PYCREATE2_VENV: PYCREATE2_VENV } });
  if (!pycreate2Ready()) return 'passed, but SKIPPED the pycreate2 client test: no Python venv with pycreate2 (needs python3-venv and PyPI)';
});
part('prepare (wasm build)', () => run('node', [join(ROOT, 'web', 'scripts', 'prepare.mjs')]));
part('typecheck (tsc)', () => run('npx', ['tsc', '--noEmit', '-p', 'tsconfig.json']));
part('vitest (units + wasm integration)', () => run('npx', ['vitest', 'run', '--config', 'vitest.config.ts']));
part('e2e (headless chromium)', () => {
  const chrome = ensureChromium();
  if (!chrome) {
    const why = process.env.CHROME_PATH ? `CHROME_PATH=${process.env.CHROME_PATH} does not exist` : 'no system Chromium, and none could be installed';
    const msg = `NO CHROMIUM FOUND (${why}): set CHROME_PATH or \`apt-get install -y chromium\`; the e2e tests did not run`;
    console.error(`\n\x1b[41m\x1b[97m ${msg} \x1b[0m\n`);
    if (process.env.CI) throw new Error(msg);
    return 'SKIPPED: no Chromium (set CHROME_PATH); fails when CI is set';
  }
  run('npx', ['vitest', 'run', '--config', 'vitest.e2e.config.ts'], { env: { ...process.env, CHROME_PATH: chrome } });
});

console.log('\nemss test summary:');
const mark = (r) => (r === 'passed' ? '✔' : r.includes('SKIPPED') ? '⚠' : '✘');
for (const [name, result] of parts) console.log(`  ${mark(result)} ${name}: ${result}`);
const failed = parts.filter(([, r]) => r.startsWith('FAILED')).length;
const skipped = parts.filter(([, r]) => r.startsWith('SKIPPED')).length;
console.log(`test parts: ${parts.length - failed - skipped} passed, ${skipped} skipped, ${failed} failed`);
process.exit(failed ? 1 : 0);
