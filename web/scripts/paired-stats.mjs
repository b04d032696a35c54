// The statistics of an A/B comparison over the same plans and seeds (`bench-paired.mjs`): each run of
// B is set against the run of A on the same plan, seed and noise, and what is reported is the mean of
// those differences with its standard error. Kept apart from the runner so it can be tested on numbers
// worked out by hand.

/** The figures compared, from one `emss-sim run --json` object; `value` is NaN when the run lacks it. */
export const FIGURES = [
  { key: 'swept', label: 'swept', digits: 3, unit: '', value: (r) => num(r.swept_coverage) },
  { key: 'accuracy', label: 'accuracy', digits: 3, unit: '', value: (r) => num(r.map_accuracy) },
  { key: 'p95_mm', label: 'position p95', digits: 0, unit: ' mm', value: (r) => num(r.pose_error?.p95_mm) },
  { key: 'p95_deg', label: 'heading p95', digits: 2, unit: '°', value: (r) => num(r.pose_error?.p95_deg) },
  // The bound is for what was swept: the length a perfect sweep of the swept share needs.
  { key: 'path_swept', label: 'path / swept bound', digits: 3, unit: '', value: (r) => num(r.path_mm) / (num(r.sweep_lower_bound_mm) * Math.max(num(r.swept_coverage), 1e-9)) },
];

function num(v) {
  return typeof v === 'number' && Number.isFinite(v) ? v : NaN;
}

/** The key that pairs a run of A with one of B. */
export function pairKey(job) {
  return `${job.map}\u0000${job.noise}\u0000${job.seed}`;
}

/**
 * The pairs of runs of A and B with the same key, both finished with a result; `unpaired` counts the
 * runs of either side left without a partner (a failed run on the other side).
 */
export function pairRuns(a, b) {
  const byKey = new Map(b.filter((x) => x.r).map((x) => [pairKey(x.job), x]));
  const pairs = [];
  for (const x of a) {
    const y = byKey.get(pairKey(x.job));
    if (x.r && y) pairs.push({ job: x.job, a: x.r, b: y.r });
  }
  return { pairs, unpaired: a.length + b.length - 2 * pairs.length };
}

/**
 * For each figure over `pairs`: n, the mean of A, the mean of B − A, and the standard error of that
 * mean (sample standard deviation over √n; NaN below two pairs). Pairs where either side lacks the
 * figure are left out of it.
 */
export function pairedDifferences(pairs) {
  return FIGURES.map((f) => {
    const rows = pairs.map((p) => [f.value(p.a), f.value(p.b)]).filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y));
    const n = rows.length;
    const d = rows.map(([x, y]) => y - x);
    const mean = (xs) => xs.reduce((s, v) => s + v, 0) / xs.length;
    const meanDiff = n ? mean(d) : NaN;
    const sd = n >= 2 ? Math.sqrt(d.reduce((s, v) => s + (v - meanDiff) ** 2, 0) / (n - 1)) : NaN;
    return { figure: f, n, meanA: n ? mean(rows.map(([x]) => x)) : NaN, meanDiff, se: sd / Math.sqrt(n) };
  });
}

/** `0.917 → +0.003 ± 0.005`: the mean of A, then B − A and its standard error, in the figure's units. */
export function formatDifference({ figure, n, meanA, meanDiff, se }) {
  if (!n) return '–';
  const k = figure.digits;
  const sign = meanDiff >= 0 ? '+' : '−';
  const err = Number.isFinite(se) ? ` ± ${se.toFixed(k)}` : '';
  return `${meanA.toFixed(k)} → ${sign}${Math.abs(meanDiff).toFixed(k)}${err}${figure.unit}`;
}

/** How many standard errors B − A is from zero (NaN without an error). */
export function standardErrors({ meanDiff, se }) {
  return Number.isFinite(se) && se > 0 ? meanDiff / se : NaN;
}
