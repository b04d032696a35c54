// Hash router for the single-page app. Pages are imported on first visit and then stay mounted
// (hidden, not destroyed) so that state such as an open serial port or a running task survives a
// look at another page.
import { renderError } from './error-panel';
import { checkRoutes, resolveRoute, type PageHandle, type Route } from './routes';
import { h } from '../ui/dom';

export interface RouterOptions {
  routes: readonly Route[];
  defaultPath: string;
  /** Receives one link per route. */
  nav: HTMLElement;
  /** Receives one `<section class="page">` per visited route. */
  host: HTMLElement;
}

interface MountedPage {
  section: HTMLElement;
  handle: Promise<PageHandle | void>;
}

export class Router {
  private readonly mounted = new Map<string, MountedPage>();
  private readonly links = new Map<string, HTMLAnchorElement>();
  private current: string | null = null;

  constructor(private readonly opts: RouterOptions) {
    checkRoutes(opts.routes);
    for (const r of opts.routes) {
      if (r.nav === false) continue;
      const a = h('a');
      a.href = `#${r.path}`;
      a.textContent = r.title;
      a.dataset.route = r.path;
      opts.nav.append(a);
      this.links.set(r.path, a);
    }
    window.addEventListener('hashchange', () => this.sync());
    this.sync();
  }

  /** The path of the page on screen. */
  get currentPath(): string | null {
    return this.current;
  }

  private sync(): void {
    const { route, redirected } = resolveRoute(location.hash, this.opts.routes, this.opts.defaultPath);
    if (redirected) history.replaceState(null, '', `#${route.path}`);
    if (route.path === this.current) return;
    const previous = this.current ? this.mounted.get(this.current) : undefined;
    if (previous) {
      previous.section.hidden = true;
      void previous.handle.then((h) => h?.hide?.());
    }
    this.current = route.path;
    document.title = `${route.title} · emss`;
    for (const [path, a] of this.links) a.classList.toggle('active', path === route.path);
    const page = this.mounted.get(route.path) ?? this.mount(route);
    page.section.hidden = false;
    void page.handle.then((h) => {
      if (this.current === route.path) h?.show?.();
    });
  }

  private mount(route: Route): MountedPage {
    const section = h('section');
    section.className = 'page';
    section.dataset.route = route.path;
    section.replaceChildren(h('p', { class: 'page-loading' }, 'Loading…'));
    this.opts.host.append(section);
    const handle = (async (): Promise<PageHandle | void> => {
      let module;
      try {
        module = await route.load();
      } catch (error) {
        renderError(section, {
          title: `The ${route.title} page could not be loaded`,
          error,
          hint: 'If you run from a checkout, stop the server and run `npm start` again: it rebuilds what is missing.',
        });
        return;
      }
      try {
        section.replaceChildren();
        return await module.mount(section);
      } catch (error) {
        renderError(section, { title: `The ${route.title} page failed to start`, error });
        return;
      }
    })();
    const page = { section, handle };
    this.mounted.set(route.path, page);
    return page;
  }
}
