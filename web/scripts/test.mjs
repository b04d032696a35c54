// `npm test`: every test, in order, failing if any part fails.
//   1. cargo test (the Rust core)   2. Vitest (TS units + the real WASM in Node)   3. e2e in headless Chromium
import { join } from 'node:path';
import { ROOT, CORE, log, run, chromePath } from './toolchain.mjs';

const parts = [];
function part(name, fn) {
  log('test', `── ${name} ──`);
  try {
    fn();
    parts.push([name, 'passed']);
  } catch (e) {
    parts.push([name, `FAILED: ${e.message}`]);
  }
}

part('rust core (cargo test)', () => run('cargo', ['test', '--manifest-path', join(CORE, 'Cargo.toml')]));
part('prepare (wasm build)', () => run('node', [join(ROOT, 'web', 'scripts', 'prepare.mjs')]));
part('vitest (units + wasm integration)', () => run('npx', ['vitest', 'run', '--config', 'vitest.config.ts']));
part('e2e (headless chromium)', () => {
  const chrome = chromePath();
  if (!chrome) {
    const msg = 'NO CHROMIUM FOUND: set CHROME_PATH or `apt-get install -y chromium`; the e2e tests did not run';
    console.error(`\n\x1b[41m\x1b[97m ${msg} \x1b[0m\n`);
    if (process.env.CI) throw new Error(msg);
    return;
  }
  run('npx', ['vitest', 'run', '--config', 'vitest.e2e.config.ts'], { env: { ...process.env, CHROME_PATH: chrome } });
});

console.log('\nemss test summary:');
for (const [name, result] of parts) console.log(`  ${result === 'passed' ? '✔' : '✘'} ${name}: ${result}`);
const failed = parts.filter(([, r]) => r !== 'passed').length;
console.log(`test parts: ${parts.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
