import { defineConfig } from 'vitest/config';

// End-to-end tests: a real headless Chromium (playwright-core) against the app served by Vite.
export default defineConfig({
  test: {
    include: ['tests/e2e/**/*.e2e.ts'],
    environment: 'node',
    globalSetup: ['tests/e2e/support/server.ts'],
    testTimeout: 120_000,
    hookTimeout: 120_000,
    fileParallelism: false,
  },
});
