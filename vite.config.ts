import { defineConfig, type Plugin } from 'vite';
import { VitePWA } from 'vite-plugin-pwa';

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

/**
 * Installable and offline (vite-plugin-pwa, Workbox's generateSW): the built app gets a web app manifest
 * and a service worker that precaches every file of dist/ — the shell, the workers, the WASM core, the
 * bundled maps (≈ 70 kB) and their licences — so after one visit it loads and runs the emulator with the
 * network off. registerType 'prompt': a new version waits until the user presses Reload in the "update
 * available" banner (web/src/app/pwa.ts registers it; no injected inline script, for the CSP). Only in
 * the build: the dev server has no service worker.
 */
function installable(): Plugin[] {
  return VitePWA({
    registerType: 'prompt',
    injectRegister: false,
    manifest: {
      name: 'emss — environment-mapping self-sustaining robot',
      short_name: 'emss',
      description: 'Drive an iRobot Create from the browser, or an emulated one on a floor plan, offline.',
      start_url: './#/interface',
      scope: './',
      display: 'standalone',
      background_color: '#0e1318',
      theme_color: '#0e1318',
      icons: [
        { src: 'icons/icon-192.png', sizes: '192x192', type: 'image/png' },
        { src: 'icons/icon-512.png', sizes: '512x512', type: 'image/png' },
        { src: 'icons/icon-maskable-512.png', sizes: '512x512', type: 'image/png', purpose: 'maskable' },
        { src: 'icons/emss.svg', sizes: 'any', type: 'image/svg+xml' },
      ],
    },
    includeManifestIcons: false, // the glob below has them already
    workbox: {
      globPatterns: ['**/*'],
      globIgnores: ['manifest.webmanifest'], // the plugin adds it itself
      // The release .wasm is under 1 MB; a debug one is larger and must still be cached.
      maximumFileSizeToCacheInBytes: 16 * 1024 * 1024,
      navigateFallback: 'index.html',
      cleanupOutdatedCaches: true,
      // The first visit is controlled at once (nothing older to replace); an update still waits for Reload.
      clientsClaim: true,
    },
    devOptions: { enabled: false },
  });
}

// The app lives in web/, static assets (maps, icons) in public/, the build goes to dist/.
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  plugins: [contentSecurityPolicy(), installable()],
  server: { host: '127.0.0.1', port: 5173, strictPort: true },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true, headers: { 'Content-Security-Policy': CONTENT_SECURITY_POLICY } },
  worker: { format: 'es' },
  build: { outDir: '../dist', emptyOutDir: true, target: 'es2022' },
});
