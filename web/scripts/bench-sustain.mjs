#!/usr/bin/env node
// Self-sustaining benchmark (issue 11 §5): the mission (Spline Discovery, docking when the battery says
// so, charging, resuming) for a working day on every floor plan (public/maps, and ../shared/maps when
// present), noise on, several seeds. Each run is `emss-sim run --task mission --dock … --json`
// (release build): the figures come from the emulator's truth (contacts, battery, falls) and the
// exploration metrics. The table goes into docs/BENCHMARKS.md between <!-- sustain:start --> and
// <!-- sustain:end --> (other sections untouched).
//
//   node web/scripts/bench-sustain.mjs [--sim-s 28800] [--seeds 3] [--jobs <cpus>] [--maps a,b] [--no-build] [--bin path/to/emss-sim]
//                                      [--set setting=value …] [--out docs/BENCHMARKS.md] [--maps-dir DIR] [--from-raw <file>]
//
// `--maps-dir` runs on the plans of another folder with an index.json (e.g. from
// web/scripts/dev/synth-floorplans.mjs) instead of the bundled ones, into DIR/BENCHMARKS.md unless `--out` is given.
// --from-raw re-renders the table from a previous run's raw results (core-rs/target/bench-sustain.json)
// without running anything (the same --sim-s/--seeds/--set must be given for the setup line).
//
// A map without a `dock_*` pose in its index.json gets one from place-docks.mjs's rules (against a wall,
// beams into the start's room, 1.5 m free approach); the robot is told where its base is
// (`--set home_base.pose=…`) as a user marks it in the page.

import { readFileSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { emssSimBinary, loadMaps, mapsDirArg, numberArg, runJson, runPool, writeSection } from './bench-common.mjs';
import { placeDock } from './place-docks.mjs';
import { decodePngRgba } from './png-rgba.mjs';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const START = '<!-- sustain:start -->';
const END = '<!-- sustain:end -->';

function parseArgs(argv) {
  const o = { simS: 28800, seeds: 3, jobs: os.cpus().length, maps: null, mapsDir: null, bin: null, build: true, settings: [], out: path.join(repo, 'docs', 'BENCHMARKS.md'), fromRaw: null };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--sim-s') o.simS = numberArg(a, v(), 60, 86400);
    else if (a === '--seeds') o.seeds = Math.round(numberArg(a, v(), 1, 100));
    else if (a === '--jobs') o.jobs = Math.round(numberArg(a, v(), 1, 256));
    else if (a === '--maps') o.maps = v().split(',').filter(Boolean);
    else if (a === '--maps-dir') o.mapsDir = mapsDirArg(v());
    else if (a === '--no-build') o.build = false;
    else if (a === '--bin') o.bin = path.resolve(v());
    else if (a === '--set') {
      const kv = v();
      if (!/^[a-z_.]+=.+$/.test(kv)) throw new Error(`--set ${JSON.stringify(kv)} is not setting=value`);
      o.settings.push(kv);
    }
    else if (a === '--out') o.out = path.resolve(v());
    else if (a === '--from-raw') o.fromRaw = path.resolve(v());
    else throw new Error(`unknown option ${a}`);
  }
  if (o.mapsDir && !argv.includes('--out')) o.out = path.join(path.resolve(o.mapsDir), 'BENCHMARKS.md');
  return o;
}

/** The map's Home Base: from its index.json, or placed by the bundled maps' rules. */
function dockOf(map) {
  if (Number.isFinite(map.dock_x_mm)) return { x: map.dock_x_mm, y: map.dock_y_mm, h: map.dock_heading_deg, placed: false };
  const d = placeDock(map, decodePngRgba(readFileSync(map.png), map.file));
  return { x: d.dock_x_mm, y: d.dock_y_mm, h: d.dock_heading_deg, placed: true };
}

function runOne(bin, job) {
  const { map, dock } = job;
  const pose = `${dock.x},${dock.y},${dock.h}`;
  const args = ['run', '--map', map.png, '--mm-per-px', String(map.mm_per_px), '--start', `${map.start_x_mm},${map.start_y_mm},0`,
    '--task', 'mission', '--param', 'passes=0', '--dock', pose, '--set', `home_base.pose=${pose}`,
    '--noise', 'on', '--seed', String(job.seed), '--max-sim-s', String(job.simS), '--json'];
  for (const kv of job.settings) args.push('--set', kv);
  return runJson(bin, args, job);
}

/** The stop reason without the nesting of mission → dock task ("failed: task failed: …"). */
function stopText(reason) {
  const s = String(reason);
  if (s.startsWith('simulated-time budget')) return 'ran the whole time';
  const tries = /docking failed (\d+) times/.exec(s);
  const last = s.split('task failed: ').pop();
  return (tries ? `dock failed ${tries[1]}×: ` : '') + last.replace(/\(dock\.max_attempts[^)]*\)/, '').replace(/; is home_base\.pose right.*$/, '').trim();
}

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const f = (x, d) => (Number.isFinite(x) ? x.toFixed(d) : '–');

/** How many docks' pose errors (mm, °) are within issue 11's 50 mm and 5°. */
function withinTarget(errs) {
  return errs.filter((e) => e[0] <= 50 && e[1] <= 5).length;
}

function table(results, maps, opts, wallS) {
  const cpu = os.cpus()[0]?.model?.trim() ?? 'unknown CPU';
  const lines = ['## Self-sustaining benchmark (mission, docking, charging)', ''];
  lines.push(`Generated by \`npm run bench:sustain\` on ${new Date().toISOString().slice(0, 16).replace('T', ' ')} UTC, ` +
    `${cpu} (${os.cpus().length} cores, shared), ${os.platform()} ${os.release()}, node ${process.version}; wall time ${(wallS / 60).toFixed(1)} min.`);
  lines.push('');
  lines.push(`Setup: \`emss-sim run --task mission --param passes=0 --dock <base> --set home_base.pose=<base> --noise on\`, ` +
    `${opts.simS} simulated s (${(opts.simS / 3600).toFixed(1)} h)${opts.settings.length ? `, ${opts.settings.map((s) => `\`--set ${s}\``).join(' ')}` : ''}, full battery at the start, seeds 1…${opts.seeds}, start at each map's \`start_*\` facing 0°. ` +
    'docks / attempts: arrivals on the contacts (the emulator\'s contact state) and approaches the Dock task made; strandings: the battery ran out ' +
    'off the base; falls: drops; cycles: times charging started; swept 2 h / 8 h: share of the sweepable floor the true footprint covered by then; ' +
    'why: docks made to re-anchor the pose (`mission.anchor_every_m`) / because the charge no longer covered the way home (the rest: the exploration ended); ' +
    'pose error after dock: true against tracked pose 1 s after each arrival (after the re-anchor), worst of all docks, and how many docks were within 50 mm and 5°; battery min: lowest charge; ' +
    'wall: wall time of one run.');
  lines.push('');
  lines.push('| map (base) | seed | docks / attempts | why: anchor / battery | strandings | falls | cycles | charging h | swept 2 h | swept end | pose error after dock, worst (mm, °) | within 50 mm, 5° | battery min % | stop | wall s |');
  lines.push('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|');
  for (const m of maps) {
    const rs = results.filter((x) => x.job.map.name === m.name).sort((a, b) => a.job.seed - b.job.seed);
    for (const x of rs) {
      const base = `${m.name} (${x.job.dock.x}, ${x.job.dock.y}, ${x.job.dock.h}°${x.job.dock.placed ? ', placed' : ''})`;
      if (x.error) {
        lines.push(`| ${base} | ${x.job.seed} | failed: ${x.error} |||||||||||||`);
        continue;
      }
      const r = x.r;
      const s = r.sustain ?? {};
      const errs = s.pose_error_after_dock ?? [];
      const worstD = errs.length ? Math.max(...errs.map((e) => e[0])) : NaN;
      const worstA = errs.length ? Math.max(...errs.map((e) => e[1])) : NaN;
      lines.push(`| ${base} | ${x.job.seed} | ${s.docks} / ${s.dock_attempts} | ${r.anchor_docks ?? '–'} / ${r.battery_docks ?? '–'} | ${s.strandings} | ${s.falls} | ${s.charge_cycles} | ` +
        `${f(s.time_charging_s / 3600, 1)} | ${f(s.swept_coverage_2h, 2)} | ${f(r.swept_coverage, 2)} | ${f(worstD, 0)}, ${f(worstA, 1)} | ${withinTarget(errs)}/${errs.length} | ` +
        `${f(s.battery_min_percent, 0)} | ${stopText(r.stop_reason)} | ${f(r.wall_s, 0)} |`);
    }
  }
  const ok = results.filter((x) => x.r).map((x) => x.r);
  if (ok.length) {
    const docks = ok.reduce((a, r) => a + (r.sustain?.docks ?? 0), 0);
    const attempts = ok.reduce((a, r) => a + (r.sustain?.dock_attempts ?? 0), 0);
    const strand = ok.reduce((a, r) => a + (r.sustain?.strandings ?? 0), 0);
    const allErr = ok.flatMap((r) => r.sustain?.pose_error_after_dock ?? []);
    const anchor = ok.reduce((a, r) => a + (r.anchor_docks ?? 0), 0);
    const battery = ok.reduce((a, r) => a + (r.battery_docks ?? 0), 0);
    lines.push('');
    lines.push(`Over all ${ok.length} runs: ${docks} docks in ${attempts} approaches (${f((100 * docks) / Math.max(1, attempts), 0)} %), ${strand} strandings, ` +
      `mean pose error after a dock ${f(mean(allErr.map((e) => e[0])), 0)} mm / ${f(mean(allErr.map((e) => e[1])), 1)}° (worst ${f(Math.max(...allErr.map((e) => e[0])), 0)} mm / ${f(Math.max(...allErr.map((e) => e[1])), 1)}°), ` +
      `${withinTarget(allErr)} of ${allErr.length} docks within 50 mm and 5°; ${anchor} docks to re-anchor the pose, ${battery} because of the battery.`);
    // Why approaches were spoiled and docks failed (the mission's `dock_misses`), most frequent first.
    const why = new Map();
    for (const r of ok) {
      for (const [k, n] of Object.entries(r.figures?.dock_misses ?? {})) {
        const key = k.replace(/; gave up after \d+ approaches.*$/, '').replace(/\(dock\.max_attempts[^)]*\)/, '').replace(/; is home_base\.pose right.*$/, '').replace(/^failed: task failed: /, 'failed: ').trim();
        why.set(key, (why.get(key) ?? 0) + n);
      }
    }
    if (why.size) {
      lines.push('');
      lines.push(`Missed approaches and failed docks by reason: ${[...why].sort((a, b) => b[1] - a[1]).map(([k, n]) => `${n}× ${k}`).join('; ')}.`);
    }
  }
  return lines.join('\n');
}


async function main() {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`bench-sustain: ${e.message}`);
    process.exit(2);
  }
  const maps = loadMaps(opts.maps, opts.mapsDir);
  if (opts.fromRaw) {
    // Re-render only: the runs' results as the last run wrote them.
    const raw = JSON.parse(readFileSync(opts.fromRaw, 'utf8'));
    if (!Array.isArray(raw?.runs) || !Number.isFinite(raw?.wall_s)) {
      console.error(`bench-sustain: ${opts.fromRaw} is not a raw results file ({ wall_s, runs: [...] })`);
      process.exit(2);
    }
    const runs = raw.runs;
    const results = runs.map(({ map, seed, dock, error, ...r }) => {
      const m = maps.find((x) => x.name === map) ?? { name: map };
      return { job: { map: m, seed, dock: Number.isFinite(dock?.x) ? dock : dockOf(m) }, error, r: error ? undefined : r };
    });
    const used = maps.filter((m) => results.some((x) => x.job.map === m));
    const wallS = raw.wall_s;
    writeSection(opts.out, START, END, table(results, used, opts, wallS));
    console.log(`bench-sustain: re-rendered ${path.relative(repo, opts.out)} from ${path.relative(repo, opts.fromRaw)}`);
    return;
  }
  const bin = opts.bin ?? emssSimBinary('bench-sustain', opts.build);
  if (!maps.length) {
    console.error('bench-sustain: no maps found');
    process.exit(2);
  }
  const jobs = [];
  for (const map of maps) {
    let dock;
    try {
      dock = dockOf(map);
    } catch (e) {
      console.error(`bench-sustain: ${map.name}: no Home Base placed: ${e.message}`);
      continue;
    }
    for (let seed = 1; seed <= opts.seeds; seed++) jobs.push({ map, dock, seed, simS: opts.simS, settings: opts.settings });
  }
  jobs.sort((a, b) => (b.map.robot_sweepable_area_m2 ?? 0) - (a.map.robot_sweepable_area_m2 ?? 0));
  console.log(`bench-sustain: ${jobs.length} runs of ${opts.simS} simulated s, ${opts.jobs} in parallel`);
  const { results, wallS } = await runPool(jobs, opts.jobs, (job) => runOne(bin, job), (res, n, total, el) => {
    const s = res.r?.sustain;
    const what = res.r ? `docks ${s?.docks} strandings ${s?.strandings} cycles ${s?.charge_cycles} swept ${res.r.swept_coverage?.toFixed(2)} wall ${res.r.wall_s.toFixed(0)} s — ${res.r.stop_reason}` : `ERROR ${res.error}`;
    console.log(`[${n}/${total} ${el.toFixed(0)} s] ${res.job.map.name} seed ${res.job.seed}: ${what}`);
  });
  const used = maps.filter((m) => jobs.some((j) => j.map === m));
  writeSection(opts.out, START, END, table(results, used, opts, wallS));
  // Beside a table written elsewhere, so two runs side by side (an A/B with --bin) keep their own.
  const raw = opts.out !== path.join(repo, 'docs', 'BENCHMARKS.md') ? path.join(path.dirname(opts.out), 'bench-sustain.json') : path.join(repo, 'core-rs', 'target', 'bench-sustain.json');
  writeFileSync(raw, JSON.stringify({ wall_s: wallS, runs: results.map((x) => ({ ...x.r, map: x.job.map.name, seed: x.job.seed, dock: x.job.dock, error: x.error })) }, null, 1));
  console.log(`bench-sustain: wrote ${path.relative(repo, opts.out)} (raw: ${path.relative(repo, raw)}) in ${(wallS / 60).toFixed(1)} min`);
  if (results.some((x) => x.error)) process.exitCode = 1;
}

main();
