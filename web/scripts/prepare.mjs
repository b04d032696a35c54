// Brings a fresh clone to a runnable state, skipping every step that is already up to date:
// npm packages, the wasm32 target, the wasm-bindgen CLI matching Cargo.lock, the core built to WASM.
// Usage: node web/scripts/prepare.mjs [--release]   (--release also runs wasm-opt for `npm run build`)
import { existsSync, mkdirSync, statSync, writeFileSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import {
  ROOT, CORE, GENERATED, WASM_TARGET, log, run, capture, lockedWasmBindgenVersion, wasmBindgenBin, wasmBindgenVersion,
  userToolsRoot, optimiseWasm,
} from './toolchain.mjs';

const release = process.argv.includes('--release');

function ensureNpmPackages() {
  const marker = join(ROOT, 'node_modules', '.package-lock.json');
  const lock = join(ROOT, 'package-lock.json');
  if (existsSync(marker) && statSync(marker).mtimeMs >= statSync(lock).mtimeMs) return;
  log('npm', 'installing npm packages');
  run('npm', existsSync(lock) ? ['ci', '--no-audit', '--no-fund'] : ['install', '--no-audit', '--no-fund']);
}

function ensureWasmTarget() {
  const installed = capture('rustup', ['target', 'list', '--installed']);
  if (installed === null) throw new Error('rustup is not on PATH: install Rust with rustup (https://rustup.rs)');
  if (installed.split('\n').includes(WASM_TARGET)) return;
  log('rust', `adding the ${WASM_TARGET} target`);
  run('rustup', ['target', 'add', WASM_TARGET]);
}

function ensureWasmBindgenCli() {
  const want = lockedWasmBindgenVersion();
  if (wasmBindgenVersion(wasmBindgenBin(want)) === want) return;
  const root = userToolsRoot(want);
  log('wasm-bindgen', `installing wasm-bindgen-cli ${want} into ${root} (once per user and version; takes a few minutes)`);
  // No --locked: the CLI's own lock file names crate versions the registry may no longer serve.
  run('cargo', ['install', 'wasm-bindgen-cli', '--version', want, '--root', root]);
}

function buildCore() {
  log('core', `building core-rs for ${WASM_TARGET}`);
  run('cargo', ['build', '--release', '-p', 'emss-wasm', '--lib', '--target', WASM_TARGET, '--manifest-path', join(CORE, 'Cargo.toml')]);
  const wasm = join(CORE, 'target', WASM_TARGET, 'release', 'emss_wasm.wasm');
  const stamp = join(GENERATED, '.stamp');
  const wanted = `${statSync(wasm).mtimeMs} ${release ? 'opt' : 'dev'}`;
  const outputs = ['emss_core.js', 'emss_core_bg.wasm', 'emss_core.d.ts'].map((f) => join(GENERATED, f));
  if (existsSync(stamp) && readFileSync(stamp, 'utf8') === wanted && outputs.every((f) => existsSync(f))) return;
  mkdirSync(GENERATED, { recursive: true });
  // The page imports the bindings as `emss_core.js`: the core as the page sees it, whatever crate
  // carries the bindings.
  run(wasmBindgenBin(), [wasm, '--target', 'web', '--out-dir', GENERATED, '--out-name', 'emss_core']);
  if (release) {
    log('core', 'optimising the .wasm with wasm-opt (binaryen from npm)');
    const out = join(GENERATED, 'emss_core_bg.wasm');
    optimiseWasm(out, out);
  }
  writeFileSync(stamp, wanted);
}

try {
  ensureNpmPackages();
  ensureWasmTarget();
  ensureWasmBindgenCli();
  buildCore();
} catch (e) {
  console.error(`\x1b[31m[emss prepare] ${e.message}\x1b[0m`);
  process.exit(1);
}
