import { defineConfig, type Plugin } from 'vite';

/**
 * The built app's Content-Security-Policy: everything from this origin only, WebAssembly compiled
 * from a fetched module (`'wasm-unsafe-eval'`, not `'unsafe-eval'`), no inline script. Inline styles
 * stay allowed: popped-out viewports get the page's style sheets copied in as text. The icon is a
 * data: URL, downloads are blob: URLs. In development Vite's client needs more, so the policy is
 * only put on the build (`npm run build`, served by `npm run preview`).
 */
export const CONTENT_SECURITY_POLICY = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "style-src 'self' 'unsafe-inline'",
  "img-src 'self' data: blob:",
  "worker-src 'self'",
  "connect-src 'self'",
  "object-src 'none'",
  "base-uri 'self'",
  "form-action 'self'",
].join('; ');

function contentSecurityPolicy(): Plugin {
  return {
    name: 'emss-content-security-policy',
    apply: 'build',
    transformIndexHtml: {
      order: 'post',
      handler: (html) =>
        html.replace('<meta charset="utf-8" />', `<meta charset="utf-8" />\n    <meta http-equiv="Content-Security-Policy" content="${CONTENT_SECURITY_POLICY}" />`),
    },
  };
}

// The app lives in web/, static assets (maps, icons) in public/, the build goes to dist/.
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  plugins: [contentSecurityPolicy()],
  server: { host: '127.0.0.1', port: 5173, strictPort: true },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true, headers: { 'Content-Security-Policy': CONTENT_SECURITY_POLICY } },
  worker: { format: 'es' },
  build: { outDir: '../dist', emptyOutDir: true, target: 'es2022' },
});
