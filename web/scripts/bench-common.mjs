// What the benchmark scripts share: the floor plans they run on (public/maps and, when present,
// ../shared/maps beside the checkout, or beside the main checkout in a git worktree; same name: the
// first wins), the release emss-sim, one JSON run, a pool of runs, and the marked section they write.
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** A command-line number within [lo, hi]; throws naming the flag, the value and the range. */
export function numberArg(flag, value, lo, hi) {
  const x = Number(value);
  if (!Number.isFinite(x) || x < lo || x > hi) throw new Error(`${flag} ${JSON.stringify(value)} is outside the allowed range [${lo}, ${hi}]`);
  return x;
}

/** The `--maps-dir` value as an absolute folder; throws naming it when it has no index.json. */
export function mapsDirArg(value) {
  const dir = path.resolve(value);
  if (!existsSync(path.join(dir, 'index.json'))) throw new Error(`--maps-dir ${value}: no index.json in ${dir}`);
  return dir;
}

/**
 * Maps of public/maps and, when present, ../shared/maps (same name: the first wins); with `mapsDir`
 * (a folder with an index.json of the same convention, e.g. from web/scripts/dev/synth-floorplans.mjs)
 * only that folder's maps.
 */
export function loadMaps(filter, mapsDir = null) {
  if (mapsDir) return mapsOf([mapsDir], filter);
  const dirs = [path.join(repo, 'public', 'maps'), path.resolve(repo, '..', 'shared', 'maps')];
  // In a git worktree the shared folder sits beside the main checkout, not beside the worktree.
  const common = spawnSync('git', ['rev-parse', '--path-format=absolute', '--git-common-dir'], { cwd: repo, encoding: 'utf8' });
  if (common.status === 0 && common.stdout.trim()) dirs.push(path.resolve(common.stdout.trim(), '..', '..', 'shared', 'maps'));
  return mapsOf(dirs, filter);
}

function mapsOf(dirs, filter) {
  const seen = new Map();
  for (const dir of dirs) {
    const index = path.join(dir, 'index.json');
    if (!existsSync(index)) continue;
    for (const m of JSON.parse(readFileSync(index, 'utf8')).maps) {
      if (seen.has(m.name) || !existsSync(path.join(dir, m.file))) continue;
      if (filter && !filter.includes(m.name)) continue;
      seen.set(m.name, { ...m, png: path.join(dir, m.file) });
    }
  }
  return [...seen.values()];
}


/** Builds (unless `build` is false) and returns the release `emss-sim`, or exits naming the problem. */
export function emssSimBinary(tag, build) {
  if (build) {
    console.log(`${tag}: cargo build --release --bin emss-sim …`);
    const b = spawnSync('cargo', ['build', '--release', '--bin', 'emss-sim', '--manifest-path', path.join(repo, 'core-rs', 'Cargo.toml')], { stdio: 'inherit' });
    if (b.status !== 0) process.exit(b.status ?? 1);
  }
  const bin = path.join(repo, 'core-rs', 'target', 'release', process.platform === 'win32' ? 'emss-sim.exe' : 'emss-sim');
  if (!existsSync(bin)) {
    console.error(`${tag}: ${bin} not found (run without --no-build)`);
    process.exit(2);
  }
  return bin;
}

/** One `emss-sim` run whose stdout is one JSON object: `{ job, r }`, or `{ job, error }` saying why not. */
export function runJson(bin, args, job) {
  return new Promise((resolve) => {
    const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    child.stdout.on('data', (d) => (out += d));
    child.stderr.on('data', (d) => (err += d));
    child.on('close', (code) => {
      if (code !== 0) return resolve({ job, error: `exit ${code}: ${err.trim().split('\n')[0]}` });
      try {
        resolve({ job, r: JSON.parse(out) });
      } catch (e) {
        resolve({ job, error: `not JSON: ${e.message}` });
      }
    });
  });
}

/** Runs `jobs` through `run`, `parallel` at a time; `done(result, finished, total, elapsed_s)` after each. */
export async function runPool(jobs, parallel, run, done) {
  const t0 = Date.now();
  const results = [];
  let next = 0;
  const worker = async () => {
    while (next < jobs.length) {
      const res = await run(jobs[next++]);
      results.push(res);
      done(res, results.length, jobs.length, (Date.now() - t0) / 1000);
    }
  };
  await Promise.all(Array.from({ length: Math.min(parallel, jobs.length) }, worker));
  return { results, wallS: (Date.now() - t0) / 1000 };
}

/** Replaces the text between the `start` and `end` markers of `out` (or appends the section). */
export function writeSection(out, start, end, body) {
  const section = `${start}\n${body}\n${end}`;
  let text = existsSync(out) ? readFileSync(out, 'utf8') : '';
  const a = text.indexOf(start);
  const b = text.indexOf(end);
  if (a >= 0 && b > a) text = text.slice(0, a) + section + text.slice(b + end.length);
  else text = (text.trim() ? text.trimEnd() + '\n\n' : '# Benchmarks\n\n') + section + '\n';
  mkdirSync(path.dirname(out), { recursive: true });
  writeFileSync(out, text);
}
