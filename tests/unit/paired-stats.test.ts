// The A/B comparison's statistics (web/scripts/paired-stats.mjs) on numbers worked out by hand, and
// the runner's arguments (web/scripts/bench-paired.mjs): bad values are refused by name.
import { describe, expect, it } from 'vitest';
import { FIGURES, formatDifference, pairRuns, pairedDifferences, standardErrors } from '../../web/scripts/paired-stats.mjs';
import { parseArgs } from '../../web/scripts/bench-paired.mjs';

/** An `emss-sim run --json` result with the figures the comparison reads. */
function run(accuracy: number, extra: Record<string, unknown> = {}) {
  return { swept_coverage: 0.5, map_accuracy: accuracy, path_mm: 100_000, sweep_lower_bound_mm: 50_000, pose_error: { p95_mm: 300, p95_deg: 3 }, ...extra };
}
const job = (map: string, seed: number, noise = 'on') => ({ map, seed, noise });
const figure = (key: string) => FIGURES.findIndex((f) => f.key === key);

describe('paired differences', () => {
  it('pairs runs by plan, noise and seed, and leaves out a run whose partner failed', () => {
    const a = [{ job: job('p', 1), r: run(0.8) }, { job: job('p', 2), r: run(0.9) }, { job: job('q', 1), r: run(0.7) }, { job: job('p', 1, 'off'), r: run(0.6) }];
    const b = [{ job: job('p', 2), r: run(0.92) }, { job: job('p', 1), r: run(0.83) }, { job: job('q', 1), error: 'exit 1' }, { job: job('p', 1, 'off'), r: run(0.5) }];
    const { pairs, unpaired } = pairRuns(a, b);
    expect(pairs.map((p) => [p.job.map, p.job.seed, p.job.noise])).toEqual([['p', 1, 'on'], ['p', 2, 'on'], ['p', 1, 'off']]);
    expect(pairs.map((p) => (p.b as { map_accuracy: number }).map_accuracy)).toEqual([0.83, 0.92, 0.5]);
    expect(unpaired).toBe(2);
  });

  it('gives the mean of B − A and its standard error', () => {
    // Differences 0.03, 0.02, 0.00: mean 1/60, sample sd √(7/3)/100, standard error that over √3.
    const pairs = [[0.8, 0.83], [0.9, 0.92], [0.85, 0.85]].map(([x, y], i) => ({ job: job('p', i), a: run(x), b: run(y) }));
    const d = pairedDifferences(pairs)[figure('accuracy')];
    expect(d.n).toBe(3);
    expect(d.meanA).toBeCloseTo(0.85, 12);
    expect(d.meanDiff).toBeCloseTo(1 / 60, 12);
    expect(d.se).toBeCloseTo(Math.sqrt(7 / 3) / 100 / Math.sqrt(3), 12);
    expect(standardErrors(d)).toBeCloseTo(1 / 60 / (Math.sqrt(7 / 3) / 100 / Math.sqrt(3)), 9);
    expect(formatDifference(d)).toBe('0.850 → +0.017 ± 0.009');
  });

  it('takes the path over the swept bound, and leaves a run without a figure out of that figure only', () => {
    // 100 m of path over a 50 m bound of which 0.5 was swept: 4; B's 120 m over 0.6 of it: 4 as well.
    const pairs = [
      { job: job('p', 1), a: run(0.8), b: run(0.8, { path_mm: 120_000, swept_coverage: 0.6 }) },
      { job: job('p', 2), a: run(0.8, { pose_error: undefined }), b: run(0.9) },
    ];
    const diffs = pairedDifferences(pairs);
    const path = diffs[figure('path_swept')];
    expect([path.n, path.meanA, path.meanDiff]).toEqual([2, 4, 0]);
    const pose = diffs[figure('p95_mm')];
    expect(pose.n).toBe(1);
    expect(Number.isNaN(pose.se)).toBe(true);
    expect(formatDifference(pose)).toBe('300 → +0 mm');
    expect(formatDifference({ ...pose, meanDiff: -12.4, se: 3.2 })).toBe('300 → −12 ± 3 mm');
  });

  it('says nothing of a figure no pair has', () => {
    const d = pairedDifferences([])[figure('swept')];
    expect(d.n).toBe(0);
    expect(formatDifference(d)).toBe('–');
  });
});

describe('bench-paired arguments', () => {
  it('reads a settings comparison over fresh seeds', () => {
    const o = parseArgs(['--b-set', 'tracker.unread_turn=true', '--seeds', '8', '--first-seed', '17', '--noise', 'off', '--jobs', '2', '--model', 'create2']);
    expect([o.bSet, o.aSet, o.seeds, o.firstSeed, o.noise, o.jobs, o.localisation, o.budgetS, o.model]).toEqual([['tracker.unread_turn=true'], [], 8, 17, 'off', 2, 'walls', 7200, 'create2']);
  });

  it('refuses bad values by name', () => {
    expect(() => parseArgs(['--b-set', 'unread_turn'])).toThrow(/--b-set "unread_turn": wants setting=value/);
    expect(() => parseArgs(['--seeds', '0'])).toThrow(/--seeds "0" is outside the allowed range \[1, 1000\]/);
    expect(() => parseArgs(['--noise', 'both'])).toThrow(/--noise "both": allowed on \| off/);
    expect(() => parseArgs(['--model', 'roomba'])).toThrow(/--model "roomba": allowed create \| create2/);
    expect(() => parseArgs(['--maps-dir', '/nonexistent-plans'])).toThrow(/no index.json/);
    expect(() => parseArgs(['--seed', '3'])).toThrow(/unknown option --seed/);
    expect(() => parseArgs(['--a-bin'])).toThrow(/--a-bin needs a value/);
  });
});
