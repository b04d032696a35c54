#!/usr/bin/env node
// A/B comparison of two builds or two settings (issue 12's measure, docs/BENCHMARKS.md "paired runs"):
// every plan × seed is run with A and with B (`emss-sim run --json`, Spline Discovery by default, 2
// simulated hours, noise on), each B run is set against the A run of the same plan and seed, and the
// table gives A's mean and the mean of B − A with its standard error, per group of plans and over all.
// A run's path parts from its partner's within minutes (the robot is chaotic), so a difference is only
// worth something over many pairs, and two equal builds have measured 2.5 standard errors apart: ask for
// 3 or more, and repeat a gain on fresh seeds (`--first-seed 17`).
//
//   node web/scripts/bench-paired.mjs [--a-bin PATH] [--b-bin PATH] [--a-set key=value …] [--b-set key=value …]
//        [--maps a,b] [--maps-dir DIR …] [--seeds 16] [--first-seed 1] [--noise on|off] [--localisation walls]
//        [--task spline-discovery] [--model create|create2] [--budget-s 7200] [--jobs <cpus>] [--no-build] [--out FILE]
//
// Without `--a-bin`/`--b-bin` both sides use this checkout's release emss-sim (built first unless
// `--no-build`): then `--b-set` (or `--a-set`) is the difference, e.g. `--b-set tracker.unread_turn=true`.
// `--maps-dir` adds the plans of a folder with an index.json (e.g. from web/scripts/dev/synth-floorplans.mjs)
// as a group of its own, beside the bundled plans. Raw results go to `--out` (default
// core-rs/target/bench-paired.json) for a second look.

import { writeFileSync, mkdirSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { emssSimBinary, loadMaps, mapsDirArg, numberArg, runJson, runPool } from './bench-common.mjs';
import { formatDifference, pairRuns, pairedDifferences, standardErrors, FIGURES } from './paired-stats.mjs';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const MIN_PAIRS_FOR_BOLD = 10;

export function parseArgs(argv) {
  const o = {
    aBin: null, bBin: null, aSet: [], bSet: [], maps: null, mapsDirs: [], seeds: 16, firstSeed: 1, noise: 'on',
    localisation: 'walls', task: 'spline-discovery', model: 'create', budgetS: 7200, jobs: os.cpus().length, build: true,
    out: path.join(repo, 'core-rs', 'target', 'bench-paired.json'),
  };
  const setting = (flag, v) => {
    if (!/^[a-z_][a-z0-9_.]*=.+$/.test(v)) throw new Error(`${flag} ${JSON.stringify(v)}: wants setting=value, e.g. tracker.unread_turn=true`);
    return v;
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--a-bin') o.aBin = path.resolve(v());
    else if (a === '--b-bin') o.bBin = path.resolve(v());
    else if (a === '--a-set') o.aSet.push(setting(a, v()));
    else if (a === '--b-set') o.bSet.push(setting(a, v()));
    else if (a === '--maps') o.maps = v().split(',').filter(Boolean);
    else if (a === '--maps-dir') o.mapsDirs.push(mapsDirArg(v()));
    else if (a === '--seeds') o.seeds = Math.round(numberArg(a, v(), 1, 1000));
    else if (a === '--first-seed') o.firstSeed = Math.round(numberArg(a, v(), 0, 1e9));
    else if (a === '--noise') {
      o.noise = v();
      if (!['on', 'off'].includes(o.noise)) throw new Error(`--noise ${JSON.stringify(o.noise)}: allowed on | off`);
    } else if (a === '--localisation') o.localisation = v();
    else if (a === '--task') o.task = v();
    else if (a === '--model') {
      o.model = v();
      if (!['create', 'create2'].includes(o.model)) throw new Error(`--model ${JSON.stringify(o.model)}: allowed create | create2`);
    }
    else if (a === '--budget-s') o.budgetS = numberArg(a, v(), 1, 86400);
    else if (a === '--jobs') o.jobs = Math.round(numberArg(a, v(), 1, 256));
    else if (a === '--no-build') o.build = false;
    else if (a === '--out') o.out = path.resolve(v());
    else throw new Error(`unknown option ${a}`);
  }
  return o;
}

function runOne(job) {
  const m = job.plan;
  const args = ['run', '--map', m.png, '--mm-per-px', String(m.mm_per_px), '--start', `${m.start_x_mm},${m.start_y_mm},0`,
    '--task', job.task, '--noise', job.noise, '--seed', String(job.seed), '--max-sim-s', String(job.budgetS), '--json',
    '--set', `tracker.localisation=${job.localisation}`, '--model', job.model];
  for (const s of job.sets) args.push('--set', s);
  return runJson(job.bin, args, job);
}

function table(groups, resultsA, resultsB) {
  const lines = [`| plans | pairs | ${FIGURES.map((f) => f.label).join(' | ')} |`, `|---|---|${FIGURES.map(() => '---').join('|')}|`];
  for (const [name, keep] of groups) {
    const { pairs } = pairRuns(resultsA.filter((x) => keep(x.job)), resultsB.filter((x) => keep(x.job)));
    const diffs = pairedDifferences(pairs);
    const cells = diffs.map((d) => {
      const z = standardErrors(d);
      // Bold from 3 standard errors over enough pairs for the error to mean something: the least a
      // difference needs to be more than chaos.
      return d.n >= MIN_PAIRS_FOR_BOLD && Math.abs(z) >= 3 ? `**${formatDifference(d)}**` : formatDifference(d);
    });
    lines.push(`| ${name} | ${pairs.length} | ${cells.join(' | ')} |`);
  }
  return lines.join('\n');
}

async function main() {
  let o;
  try {
    o = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`bench-paired: ${e.message}`);
    process.exit(2);
  }
  const needBuild = !o.aBin || !o.bBin;
  const built = needBuild ? emssSimBinary('bench-paired', o.build) : null;
  const aBin = o.aBin ?? built;
  const bBin = o.bBin ?? built;
  if (aBin === bBin && o.aSet.join() === o.bSet.join()) {
    console.warn('bench-paired: A and B are the same build with the same settings: the differences measure chaos alone');
  }
  // The repository's own plans, and those of ../shared/maps when present, are two groups.
  const own = path.join(repo, 'public', 'maps');
  const plans = loadMaps(o.maps).map((p) => ({ ...p, group: p.png.startsWith(own + path.sep) ? 'bundled' : 'shared' }));
  for (const dir of o.mapsDirs) plans.push(...loadMaps(null, dir).map((p) => ({ ...p, group: path.basename(dir) })));
  if (!plans.length) {
    console.error(`bench-paired: no plans${o.maps ? ` named ${o.maps.join(', ')}` : ''} (public/maps/index.json, --maps-dir)`);
    process.exit(2);
  }
  const jobs = [];
  for (const plan of plans) {
    for (let seed = o.firstSeed; seed < o.firstSeed + o.seeds; seed++) {
      const base = { plan, map: `${plan.group}/${plan.name}`, group: plan.group, seed, noise: o.noise, task: o.task, model: o.model, localisation: o.localisation, budgetS: o.budgetS };
      // A and B of a pair side by side in the queue, so both meet the same load on the machine.
      jobs.push({ ...base, side: 'A', bin: aBin, sets: o.aSet }, { ...base, side: 'B', bin: bBin, sets: o.bSet });
    }
  }
  // Big plans first: they take longest, so the pool does not end waiting on one.
  jobs.sort((x, y) => (y.plan.robot_sweepable_area_m2 ?? 0) - (x.plan.robot_sweepable_area_m2 ?? 0));
  console.log(`bench-paired: ${jobs.length / 2} pairs (${plans.length} plans × ${o.seeds} seeds from ${o.firstSeed}), ${o.task}, ` +
    `${o.model}, localisation ${o.localisation}, noise ${o.noise}, ${o.budgetS} s simulated, ${o.jobs} in parallel`);
  console.log(`  A: ${aBin}${o.aSet.length ? ` --set ${o.aSet.join(' --set ')}` : ''}`);
  console.log(`  B: ${bBin}${o.bSet.length ? ` --set ${o.bSet.join(' --set ')}` : ''}`);
  const { results, wallS } = await runPool(jobs, o.jobs, runOne, (res, n, total, el) => {
    const eta = (el / n) * (total - n);
    const j = res.job;
    const what = res.r ? `accuracy ${res.r.map_accuracy.toFixed(3)} swept ${res.r.swept_coverage.toFixed(3)} wall ${res.r.wall_s.toFixed(1)} s` : `ERROR ${res.error}`;
    console.log(`[${n}/${total} ${el.toFixed(0)} s, ~${eta.toFixed(0)} s left] ${j.side} ${j.map} seed ${j.seed}: ${what}`);
  });
  const a = results.filter((x) => x.job.side === 'A');
  const b = results.filter((x) => x.job.side === 'B');
  const groupNames = [...new Set(plans.map((p) => p.group))];
  const groups = [['all', () => true], ...(groupNames.length > 1 ? groupNames.map((g) => [g, (j) => j.group === g]) : [])];
  console.log('');
  console.log(table(groups, a, b));
  const overlaps = (rs) => rs.filter((x) => x.r && x.r.overlap_steps > 0).length;
  console.log('');
  console.log(`Each cell: A's mean → B − A ± its standard error. Runs with wall overlaps: A ${overlaps(a)}, B ${overlaps(b)}. ` +
    `Wall time ${(wallS / 60).toFixed(1)} min.`);
  const failed = results.filter((x) => x.error);
  // One line per distinct error: a bad setting fails every run the same way.
  const why = new Map();
  for (const f of failed) {
    const key = `${f.job.side}: ${f.error}`;
    if (!why.has(key)) why.set(key, []);
    why.get(key).push(`${f.job.map} seed ${f.job.seed}`);
  }
  for (const [e, runs] of why) console.error(`bench-paired: ${runs.length} run(s) failed, ${e} (first: ${runs[0]})`);
  mkdirSync(path.dirname(o.out), { recursive: true });
  writeFileSync(o.out, JSON.stringify(results.map((x) => ({ side: x.job.side, map: x.job.map, seed: x.job.seed, noise: x.job.noise, sets: x.job.sets, error: x.error, ...x.r })), null, 1));
  console.log(`bench-paired: raw results in ${path.relative(process.cwd(), o.out) || o.out}`);
  if (failed.length) process.exitCode = 1;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
