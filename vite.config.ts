import { defineConfig } from 'vite';

// The app lives in web/, static assets (maps, icons) in public/, the build goes to dist/.
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  server: { host: '127.0.0.1', port: 5173, strictPort: true },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
  worker: { format: 'es' },
  build: { outDir: '../dist', emptyOutDir: true, target: 'es2022' },
});
