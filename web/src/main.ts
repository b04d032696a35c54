// The app shell: a toolbar with one link per page and a hash router.
//
// Adding a page is one line in `routes` below: a page module exports
//   export function mount(host: HTMLElement): PageHandle | void | Promise<PageHandle | void>
// (see app/routes.ts). Pages load on first visit and then stay mounted while hidden.
import { Router } from './app/router';
import type { Route } from './app/routes';
import { captureReplayRequest } from './app/replay-request';

const routes: Route[] = [
  { path: '/interface', title: 'Interface', load: () => import('./ui/interface/page') },
  { path: '/spline-lab', title: 'Spline Lab', load: () => import('./labs/spline-lab') },
  { path: '/terrain-lab', title: 'Terrain Lab', load: () => import('./labs/terrain-lab') },
  // View only, for sharing on a call; opened by the Interface's Present button in its own tab.
  { path: '/present', title: 'Present', load: () => import('./ui/present/page'), nav: false },
];

// `#/replay?file=…` is the Interface's replay of a bundled recording (app/replay-request.ts).
captureReplayRequest();
window.addEventListener('hashchange', captureReplayRequest);

new Router({
  routes,
  defaultPath: '/interface',
  nav: document.getElementById('nav')!,
  host: document.getElementById('pages')!,
});

// The built app is installable and works offline (app/pwa.ts); the dev server has no service worker.
if (import.meta.env.PROD) void import('./app/pwa').then((m) => m.registerApp());
