import { defineConfig } from 'vitest/config';

// Dev measurements that print figures for docs/BENCHMARKS.md (not tests: they assert nothing).
// npx vitest run --config web/scripts/dev/vitest.bench.config.ts
export default defineConfig({
  test: { include: ['web/scripts/dev/*.bench.test.ts'], environment: 'node', testTimeout: 600_000 },
});
