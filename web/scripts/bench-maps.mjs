// The floor plans the benchmarks run on: public/maps and, when present, ../shared/maps (beside the
// checkout, or beside the main checkout when this is a git worktree). Same name: the first wins.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** Maps of public/maps and, when present, ../shared/maps (same name: the first wins). */
export function loadMaps(filter) {
  const dirs = [path.join(repo, 'public', 'maps'), path.resolve(repo, '..', 'shared', 'maps')];
  // In a git worktree the shared folder sits beside the main checkout, not beside the worktree.
  const common = spawnSync('git', ['rev-parse', '--path-format=absolute', '--git-common-dir'], { cwd: repo, encoding: 'utf8' });
  if (common.status === 0 && common.stdout.trim()) dirs.push(path.resolve(common.stdout.trim(), '..', '..', 'shared', 'maps'));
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

