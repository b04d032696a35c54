// Vitest globalSetup for the e2e tests: one Vite dev server for the whole run, on a free port that is
// never 5173 (so a developer's `npm start` can keep running), its URL handed to the tests as
// `inject('baseUrl')`.
import { createServer as createNetServer } from 'node:net';
import { fileURLToPath } from 'node:url';
import { createServer, type ViteDevServer } from 'vite';
import type { TestProject } from 'vitest/node';

declare module 'vitest' {
  export interface ProvidedContext {
    /** Base URL of the app under test, e.g. `http://127.0.0.1:41234/` (ends with `/`). */
    baseUrl: string;
  }
}

const ROOT = fileURLToPath(new URL('../../..', import.meta.url));
const START_PORT = 5173;

/** A TCP port that is free right now on 127.0.0.1 (asked of the OS), never START_PORT. */
export async function freePort(): Promise<number> {
  for (;;) {
    const port = await new Promise<number>((resolve, reject) => {
      const s = createNetServer();
      s.once('error', reject);
      s.listen(0, '127.0.0.1', () => {
        const addr = s.address();
        s.close(() => (addr && typeof addr === 'object' ? resolve(addr.port) : reject(new Error('no port'))));
      });
    });
    if (port !== START_PORT) return port;
  }
}

let server: ViteDevServer | null = null;

export async function setup(project: TestProject): Promise<void> {
  const port = await freePort();
  server = await createServer({
    configFile: `${ROOT}vite.config.ts`,
    root: `${ROOT}web`,
    logLevel: 'warn',
    clearScreen: false,
    server: { host: '127.0.0.1', port, strictPort: true, hmr: false },
  });
  await server.listen();
  const baseUrl = `http://127.0.0.1:${port}/`;
  // Fail here, once and clearly, rather than in every test, if the page cannot even be served.
  const res = await fetch(baseUrl);
  if (!res.ok) throw new Error(`the Vite dev server at ${baseUrl} answered ${res.status} for the app's index.html`);
  project.provide('baseUrl', baseUrl);
}

export async function teardown(): Promise<void> {
  await server?.close();
  server = null;
}
