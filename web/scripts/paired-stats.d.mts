// Types of paired-stats.mjs for the TypeScript test that checks it.
export interface Figure {
  key: string;
  label: string;
  digits: number;
  unit: string;
  value(run: object): number;
}
export interface PairJob {
  map: string;
  noise: string;
  seed: number;
}
export interface SideResult {
  job: PairJob;
  r?: object;
  error?: string;
}
export interface Pair {
  job: PairJob;
  a: object;
  b: object;
}
export interface Difference {
  figure: Figure;
  n: number;
  meanA: number;
  meanDiff: number;
  se: number;
}
export const FIGURES: Figure[];
export function pairKey(job: PairJob): string;
export function pairRuns(a: SideResult[], b: SideResult[]): { pairs: Pair[]; unpaired: number };
export function pairedDifferences(pairs: Pair[]): Difference[];
export function formatDifference(d: Difference): string;
export function standardErrors(d: Pick<Difference, 'meanDiff' | 'se'>): number;
