// No import cycles in the TypeScript (web/src and tests), between files or between folders. madge reads
// every import, `import type` included, resolved through tsconfig.json as tsc and Vite resolve them.
// Shared types go down into web/src/core/types.ts instead of being imported back up.
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import madge from 'madge';
import { describe, expect, it } from 'vitest';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');

let built: ReturnType<typeof madge> | undefined;
/** The import graph of web/src and tests, built once for the whole file. */
function graph(): ReturnType<typeof madge> {
  built ??= madge(['web/src', 'tests'], {
    baseDir: ROOT,
    fileExtensions: ['ts'],
    tsConfig: resolve(ROOT, 'tsconfig.json'),
    excludeRegExp: [/\.d\.ts$/],
  });
  return built;
}

/** Folders as nodes, an edge where a file of one imports a file of another; every cycle found by DFS. */
function folderCycles(files: Record<string, string[]>): string[][] {
  const edges = new Map<string, Set<string>>();
  for (const [from, tos] of Object.entries(files)) {
    for (const to of tos) {
      const a = dirname(from);
      const b = dirname(to);
      if (a === b) continue;
      if (!edges.has(a)) edges.set(a, new Set());
      edges.get(a)!.add(b);
    }
  }
  const cycles: string[][] = [];
  const state = new Map<string, 'open' | 'done'>();
  const stack: string[] = [];
  const visit = (n: string): void => {
    state.set(n, 'open');
    stack.push(n);
    for (const m of edges.get(n) ?? []) {
      if (state.get(m) === 'open') cycles.push([...stack.slice(stack.indexOf(m)), m]);
      else if (!state.has(m)) visit(m);
    }
    stack.pop();
    state.set(n, 'done');
  };
  for (const n of [...edges.keys()].sort()) if (!state.has(n)) visit(n);
  return cycles;
}

describe('import graph', () => {
  it('madge resolves the TypeScript imports (the check is not vacuous)', async () => {
    const files = (await graph()).obj();
    expect(Object.keys(files).length).toBeGreaterThan(50);
    expect(files['web/src/runtime/core-worker.ts']).toContain('web/src/core/robot.ts');
    expect(files['web/src/runtime/messages.ts']).toContain('web/src/core/types.ts'); // an `import type`
    expect(files['web/src/main.ts']).toContain('web/src/ui/interface/page.ts'); // a lazy `import()`
  }, 60_000);

  it('has no cycle between files', async () => {
    expect((await graph()).circular()).toEqual([]);
  }, 60_000);

  it('has no cycle between folders', async () => {
    const cycles = folderCycles((await graph()).obj()).map((c) => c.join(' -> '));
    expect(cycles).toEqual([]);
  }, 60_000);

  it('the folder check finds a cycle', () => {
    expect(folderCycles({ 'a/x.ts': ['b/y.ts'], 'b/y.ts': ['c/z.ts'], 'c/z.ts': ['a/w.ts'], 'a/w.ts': [] })).toEqual([
      ['a', 'b', 'c', 'a'],
    ]);
  });
});
