#!/usr/bin/env node
// Exploration benchmark (issue 6 §5): the bounce Discovery, Spline Discovery and the frontier baseline on
// every bundled floor plan, noise on, several seeds, a simulated-time budget a Create's battery allows.
// Each run is `emss-sim run --json` (release build); the figures come from the core's
// `discovery::metrics::exploration_figures` (robot's map vs. ground truth). The table goes into
// docs/BENCHMARKS.md between <!-- explore:start --> and <!-- explore:end --> (other sections untouched).
//
//   node web/scripts/bench-explore.mjs [--budget-s 7200] [--seeds 3] [--jobs <cpus>] [--maps a,b] [--maps-dir DIR]
//                                      [--strategies discovery,spline-discovery,frontier] [--no-build] [--bin path/to/emss-sim]
//                                      [--param strategy:key=value …] [--noise on|off|both] [--out docs/BENCHMARKS.md]
//                                      [--localisation none,walls]
//
// `--maps-dir` runs on the plans of another folder with an index.json instead of the bundled ones (e.g.
// floor plans from web/scripts/dev/synth-floorplans.mjs, which no strategy was tuned on); the table
// then goes to DIR/BENCHMARKS.md unless `--out` says otherwise.
// `--localisation` lists the `tracker.localisation` values to run each strategy with (default: without
// and with the wall localisation, side by side).
// `--noise both` adds a second table with the emulator's odometry and IR noise off, to separate what a
// strategy does from what the drifting odometry does to its map.

import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { emssSimBinary, loadMaps, mapsDirArg, numberArg, runJson, runPool, writeSection } from './bench-common.mjs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const START = '<!-- explore:start -->';
const END = '<!-- explore:end -->';
const STRATEGIES = ['discovery', 'spline-discovery', 'frontier'];
const LOCALISATIONS = ['none', 'wall-heading', 'walls', 'walls-filter', 'scan-match'];

function parseArgs(argv) {
  const o = { noise: ['on'], budgetS: 7200, seeds: 3, jobs: os.cpus().length, maps: null, mapsDir: null, bin: null, strategies: STRATEGIES, build: true, params: [], localisations: ['none', 'walls'], out: path.join(repo, 'docs', 'BENCHMARKS.md') };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--budget-s') o.budgetS = numberArg(a, v(), 1, 86400);
    else if (a === '--seeds') o.seeds = Math.round(numberArg(a, v(), 1, 100));
    else if (a === '--jobs') o.jobs = Math.round(numberArg(a, v(), 1, 256));
    else if (a === '--maps') o.maps = v().split(',').filter(Boolean);
    else if (a === '--maps-dir') o.mapsDir = mapsDirArg(v());
    else if (a === '--strategies') {
      o.strategies = v().split(',').filter(Boolean);
      for (const s of o.strategies) if (!STRATEGIES.includes(s)) throw new Error(`--strategies: ${s} is not one of ${STRATEGIES.join(', ')}`);
    } else if (a === '--no-build') o.build = false;
    else if (a === '--bin') o.bin = path.resolve(v());
    else if (a === '--noise') {
      const n = v();
      if (!['on', 'off', 'both'].includes(n)) throw new Error(`--noise ${JSON.stringify(n)}: allowed on | off | both`);
      o.noise = n === 'both' ? ['on', 'off'] : [n];
    }
    else if (a === '--param') {
      const m = /^([a-z-]+):([a-z_]+=.+)$/.exec(v());
      if (!m) throw new Error('--param wants strategy:key=value');
      o.params.push({ strategy: m[1], kv: m[2] });
    } else if (a === '--localisation') {
      o.localisations = v().split(',').filter(Boolean);
      for (const l of o.localisations) if (!LOCALISATIONS.includes(l)) throw new Error(`--localisation: ${l} is not one of ${LOCALISATIONS.join(', ')}`);
    } else if (a === '--out') o.out = path.resolve(v());
    else throw new Error(`unknown option ${a}`);
  }
  // Figures of other plans go beside them, not over the bundled maps' section of docs/BENCHMARKS.md.
  if (o.mapsDir && !argv.includes('--out')) o.out = path.join(path.resolve(o.mapsDir), 'BENCHMARKS.md');
  return o;
}

function runOne(bin, job) {
  const args = ['run', '--map', job.map.png, '--mm-per-px', String(job.map.mm_per_px), '--start', `${job.map.start_x_mm},${job.map.start_y_mm},0`,
    '--task', job.strategy, '--noise', job.noise, '--seed', String(job.seed), '--max-sim-s', String(job.budgetS), '--json',
    '--set', `tracker.localisation=${job.localisation}`];
  for (const p of job.params) args.push('--param', p);
  return runJson(bin, args, job);
}

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
/** Sample standard deviation (0 for one value). */
const sd = (xs) => (xs.length < 2 ? 0 : Math.sqrt(xs.reduce((a, x) => a + (x - mean(xs)) ** 2, 0) / (xs.length - 1)));
const fmt = (xs, scale, digits) => `${(mean(xs) * scale).toFixed(digits)} ± ${(sd(xs) * scale).toFixed(digits)}`;

function table(results, maps, strategies, opts, wallS, noise) {
  const cpu = os.cpus()[0]?.model?.trim() ?? 'unknown CPU';
  const lines = [];
  lines.push(`### Noise ${noise}`);
  lines.push('');
  lines.push(`Generated by \`npm run bench:explore\` on ${new Date().toISOString().slice(0, 16).replace('T', ' ')} UTC, ` +
    `${cpu} (${os.cpus().length} cores, shared), ${os.platform()} ${os.release()}, node ${process.version}; wall time ${(wallS / 60).toFixed(1)} min.`);
  lines.push('');
  lines.push(`Setup: the Core drives the emulated Create through the OI bytes (\`emss-sim run\`), noise ${noise}, start at each map's ` +
    `\`start_*\` facing 0°, seeds 1…${opts.seeds}, simulated-time budget **${opts.budgetS} s** per run` +
    (opts.budgetS < 7200 ? ` (shortened from the 7200 s a Create's battery allows, to fit the wall time on this machine)` : ' (about what a Create\'s battery allows)') +
    (opts.params.length ? `; extra parameters: ${opts.params.map((p) => `\`${p.strategy}:${p.kv}\``).join(', ')}` : '') + '.');
  lines.push('Figures (`discovery::metrics`, the robot\'s map against the ground truth, scored on the floor plan\'s own pixels): swept = share of the ' +
    'sweepable floor the true 330 mm footprint passed over; mapped = share the robot\'s map marks free; accuracy = share of the robot\'s ' +
    'classified cells the truth agrees with; wall recall = share of wall cells bordering the sweepable floor with a robot obstacle ' +
    'cell within one cell; path / bound = true path length over (sweepable area / 330 mm), the length of a perfect sweep; path / swept bound = the same over (swept share × sweepable area / 330 mm), for what was swept. ' +
    'collisions = the emulator\'s bumper contacts (it stops the body touching a wall, never inside); wall overlaps = 15 ms steps in which the true 330 mm disc (less 0.5 mm) overlaps a wall pixel (`emss-sim run` `overlap_steps`). ' +
    'pose p95 = 95th percentile over the run of the tracked pose\'s error against the truth (mm / °, sampled every 60 ms; ' +
    '`sim::pose_error`), final = at the end; localisation = `tracker.localisation` (none: odometry alone; walls: the wall-grid ' +
    'heading prior and walls re-seen as landmarks, `engine/src/localisation/`); escaping / recovering = share of the run\'s time spent in the stall guard\'s escapes and in the turns (and back-offs) after bumps and obstacles (spline-discovery\'s `time_s`; – for the strategies without it). Mean ± sample standard deviation over the seeds; "ended" counts runs that finished by themselves before the budget.');
  lines.push('');
  lines.push('| map (sweepable m²) | strategy | localisation | swept | mapped | accuracy | wall recall | path m | sim s | collisions | wall overlaps | path / bound | path / swept bound | pose p95 mm / ° | pose final mm | escaping / recovering % | ended |');
  lines.push('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|');
  for (const m of maps) {
    for (const s of strategies) for (const loc of opts.localisations) {
      const rs = results.filter((x) => x.job.map.name === m.name && x.job.strategy === s && x.job.localisation === loc && x.job.noise === noise);
      const ok = rs.filter((x) => x.r).map((x) => x.r);
      const bad = rs.filter((x) => x.error);
      if (!ok.length) {
        lines.push(`| ${m.name} | ${s} | ${loc} | failed: ${bad[0]?.error ?? 'no runs'} ||||||||||||||`);
        continue;
      }
      const col = (k) => ok.map((r) => Number(r[k]));
      const area = ok[0].sweepable_area_m2;
      const ratio = ok.map((r) => r.path_mm / r.sweep_lower_bound_mm);
      // The issue's bound is for what was swept: the length a perfect sweep of the swept share needs.
      const sweptRatio = ok.map((r) => r.path_mm / (r.sweep_lower_bound_mm * Math.max(r.swept_coverage, 1e-9)));
      const ended = ok.filter((r) => r.finished).length;
      const pe = (k) => ok.map((r) => Number(r.pose_error?.[k] ?? NaN));
      // Where the hours went: a stall and its escape cost minutes that no path figure shows.
      const timeShare = (k) => ok.map((r) => 100 * Number(r.time_s?.[k] ?? NaN) / r.sim_s);
      const timeCell = ok.every((r) => r.time_s) ? `${fmt(timeShare('escape'), 1, 0)} / ${fmt(timeShare('recover'), 1, 0)}` : '–';
      lines.push(`| ${m.name} (${area.toFixed(0)}) | ${s} | ${loc} | ${fmt(col('swept_coverage'), 1, 2)} | ${fmt(col('mapped_coverage'), 1, 2)} | ` +
        `${fmt(col('map_accuracy'), 1, 2)} | ${fmt(col('wall_recall'), 1, 2)} | ${fmt(col('path_mm'), 0.001, 0)} | ${fmt(col('sim_s'), 1, 0)} | ` +
        `${fmt(col('collisions'), 1, 1)} | ${fmt(col('overlap_steps'), 1, 0)} | ${fmt(ratio, 1, 2)} | ${fmt(sweptRatio, 1, 2)} | ` +
        `${fmt(pe('p95_mm'), 1, 0)} / ${fmt(pe('p95_deg'), 1, 1)} | ${fmt(pe('final_mm'), 1, 0)} | ${timeCell} | ${ended}/${ok.length}${bad.length ? ` (${bad.length} failed)` : ''} |`);
    }
  }
  lines.push('');
  const reasons = new Map();
  for (const x of results.filter((x) => x.r && x.job.noise === noise)) {
    const key = `${x.job.strategy}: ${String(x.r.stop_reason).replace(/\d+(\.\d+)? s over \d+ re-plans/, 'N s over M re-plans').replace(/in \d+ s/, 'in N s')}`;
    reasons.set(key, (reasons.get(key) ?? 0) + 1);
  }
  lines.push('Stop reasons: ' + [...reasons.entries()].sort().map(([k, n]) => `${k} (${n})`).join('; ') + '.');
  return lines.join('\n');
}

function writeExploreSection(out, body, notes) {
  writeSection(out, START, END, `${body}\n${notes ? `\n${notes}\n` : ''}`.trimEnd());
}

/** Hand-written analysis kept across re-runs: whatever sits between these markers inside the section. */
function keptNotes(out) {
  if (!existsSync(out)) return '';
  const text = readFileSync(out, 'utf8');
  const a = text.indexOf('<!-- explore:notes:start -->');
  const b = text.indexOf('<!-- explore:notes:end -->');
  return a >= 0 && b > a ? text.slice(a, b + '<!-- explore:notes:end -->'.length) : '';
}

async function main() {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`bench-explore: ${e.message}`);
    process.exit(2);
  }
  const maps = loadMaps(opts.maps, opts.mapsDir);
  const bin = opts.bin ?? emssSimBinary('bench-explore', opts.build);
  if (!maps.length) {
    console.error('bench-explore: no maps found (public/maps/index.json)');
    process.exit(2);
  }
  const jobs = [];
  for (const map of maps) {
    for (const strategy of opts.strategies) {
      for (const noise of opts.noise) {
        for (const localisation of opts.localisations) {
          for (let seed = 1; seed <= opts.seeds; seed++) {
            const params = opts.params.filter((p) => p.strategy === strategy).map((p) => p.kv);
            jobs.push({ map, strategy, seed, noise, localisation, budgetS: opts.budgetS, params });
          }
        }
      }
    }
  }
  // Big maps first: they take longest, so the pool does not end waiting on one.
  jobs.sort((a, b) => (b.map.robot_sweepable_area_m2 ?? 0) - (a.map.robot_sweepable_area_m2 ?? 0));
  console.log(`bench-explore: ${jobs.length} runs (${maps.map((m) => m.name).join(', ')} × ${opts.strategies.join(', ')} × ${opts.seeds} seeds), ` +
    `budget ${opts.budgetS} s simulated, ${opts.jobs} in parallel`);
  const { results, wallS } = await runPool(jobs, opts.jobs, (job) => runOne(bin, job), (res, n, total, el) => {
    const eta = (el / n) * (total - n);
    const what = res.r
      ? `swept ${res.r.swept_coverage.toFixed(2)} mapped ${res.r.mapped_coverage.toFixed(2)} sim ${res.r.sim_s.toFixed(0)} s wall ${res.r.wall_s.toFixed(1)} s — ${res.r.stop_reason}`
      : `ERROR ${res.error}`;
    const job = res.job;
    console.log(`[${n}/${total} ${el.toFixed(0)} s, ~${eta.toFixed(0)} s left] ${job.map.name} ${job.strategy} localisation ${job.localisation} noise ${job.noise} seed ${job.seed}: ${what}`);
  });
  const body = ['## Exploration benchmark', '', ...opts.noise.map((n) => table(results, maps, opts.strategies, opts, wallS, n) + '\n')].join('\n').trimEnd();
  writeExploreSection(opts.out, body, keptNotes(opts.out));
  // Beside a table written elsewhere, so two runs side by side (an A/B with --bin) keep their own.
  const raw = opts.out !== path.join(repo, 'docs', 'BENCHMARKS.md') ? path.join(path.dirname(opts.out), 'bench-explore.json') : path.join(repo, 'core-rs', 'target', 'bench-explore.json');
  writeFileSync(raw, JSON.stringify(results.map((x) => ({ map: x.job.map.name, strategy: x.job.strategy, localisation: x.job.localisation, seed: x.job.seed, noise: x.job.noise, error: x.error, ...x.r })), null, 1));
  console.log(`bench-explore: wrote ${path.relative(repo, opts.out)} (raw results: ${path.relative(repo, raw)}) in ${(wallS / 60).toFixed(1)} min`);
  if (results.some((x) => x.error)) process.exitCode = 1;
}

main();
