// Types of bench-paired.mjs for the TypeScript test of its arguments.
export interface PairedOptions {
  aBin: string | null;
  bBin: string | null;
  aSet: string[];
  bSet: string[];
  maps: string[] | null;
  mapsDirs: string[];
  seeds: number;
  firstSeed: number;
  noise: 'on' | 'off';
  localisation: string;
  task: string;
  model: 'create' | 'create2';
  budgetS: number;
  jobs: number;
  build: boolean;
  out: string;
}
export function parseArgs(argv: string[]): PairedOptions;
