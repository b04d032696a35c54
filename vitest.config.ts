import { defineConfig } from 'vitest/config';

// Unit tests and integration tests that load the real WASM core in Node.
export default defineConfig({
  test: {
    include: ['tests/unit/**/*.test.ts', 'tests/integration/**/*.test.ts'],
    environment: 'node',
  },
});
