// The route model, kept free of the DOM so that it can be unit-tested in Node.

/** What a page may hand back from `mount`: hooks the shell calls when the page is shown or hidden. */
export interface PageHandle {
  /** Called each time the page becomes the visible page (after the first mount, too). */
  show?(): void;
  /** Called when another page is shown. The page stays mounted: a robot connection survives it. */
  hide?(): void;
}

/** A page module: `export function mount(host) {…}`. `host` is the page's own, initially empty, element. */
export interface PageModule {
  mount(host: HTMLElement): PageHandle | void | Promise<PageHandle | void>;
}

/** One line of the route table in `main.ts`. */
export interface Route {
  /** Hash path, starting with `/`, e.g. `/spline-lab` for `#/spline-lab`. */
  path: string;
  /** Shown in the toolbar and the document title. */
  title: string;
  /** Lazily imports the page, e.g. `() => import('./labs/spline-lab')`. */
  load: () => Promise<PageModule>;
  /** False: no link in the toolbar (the Present view, opened from the Interface in its own tab). */
  nav?: boolean;
}

/** The path part of a location hash: `#/spline-lab?x=1` → `/spline-lab`; empty or `#` → `/`. */
export function hashPath(hash: string): string {
  const raw = hash.startsWith('#') ? hash.slice(1) : hash;
  const path = raw.split('?')[0] ?? '';
  if (path === '' || path === '/') return '/';
  const withSlash = path.startsWith('/') ? path : `/${path}`;
  return withSlash.length > 1 && withSlash.endsWith('/') ? withSlash.slice(0, -1) : withSlash;
}

/**
 * The route a hash selects. Unknown paths (and `/`) fall back to the default route, with `redirected`
 * set so that the shell can rewrite the address bar instead of showing an empty page.
 */
export function resolveRoute(hash: string, routes: readonly Route[], defaultPath: string): { route: Route; redirected: boolean } {
  const fallback = routes.find((r) => r.path === defaultPath);
  if (!fallback) throw new Error(`default route '${defaultPath}' is not in the route table (${routes.map((r) => r.path).join(', ')})`);
  const path = hashPath(hash);
  const route = routes.find((r) => r.path === path);
  return route ? { route, redirected: false } : { route: fallback, redirected: true };
}

/** Throws on a route table that would misbehave at run time (duplicate or malformed paths). */
export function checkRoutes(routes: readonly Route[]): void {
  const seen = new Set<string>();
  for (const r of routes) {
    if (!/^\/[a-z0-9][a-z0-9-]*(\/[a-z0-9-]+)*$/.test(r.path)) {
      throw new Error(`route path '${r.path}' must look like '/name' (lower case, digits, dashes)`);
    }
    if (seen.has(r.path)) throw new Error(`route path '${r.path}' appears twice in the route table`);
    seen.add(r.path);
  }
}
