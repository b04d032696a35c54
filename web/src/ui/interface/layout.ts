// The Interface's layout, remembered across reloads (localStorage): which data panel is open, how many
// viewports there are with which layers and Follow, and the two splits (the side column's width, the
// data panel's height). Whatever is stored is validated field by field; a bad field falls back to its
// default, so a stale or hand-edited record never breaks the page. Reset layout puts the defaults back.
import { LAYERS, type LayerName } from './viewport/viewport';

export const LAYOUT_KEY = 'emss.interface.layout.v1';
export const MAX_VIEWPORTS = 4;
export const SIDE_PX = { min: 240, max: 640, default: 330 } as const;
export const DATA_PX = { min: 120, max: 600, default: 260 } as const;

/** A data panel's tab key (`history`, `serial`, `sensors`, …); the page opens it only if it has such a tab. */
export type DataTab = string;

export interface ViewportLayout {
  layers: Record<LayerName, boolean>;
  follow: boolean;
}

export interface InterfaceLayout {
  tab: DataTab;
  /** One per in-page viewport (pop-outs are not restored: a window the user closed stays closed). */
  viewports: ViewportLayout[];
  side_px: number;
  data_px: number;
}

export function defaultViewport(): ViewportLayout {
  return { layers: Object.fromEntries(LAYERS.map((l) => [l.name, true])) as Record<LayerName, boolean>, follow: true };
}

export function defaultLayout(): InterfaceLayout {
  return { tab: 'history', viewports: [defaultViewport()], side_px: SIDE_PX.default, data_px: DATA_PX.default };
}

function clampPx(v: unknown, r: { min: number; max: number; default: number }): number {
  return typeof v === 'number' && Number.isFinite(v) ? Math.round(Math.min(r.max, Math.max(r.min, v))) : r.default;
}

function parseViewport(v: unknown): ViewportLayout {
  const d = defaultViewport();
  if (typeof v !== 'object' || v === null) return d;
  const r = v as { layers?: unknown; follow?: unknown };
  const layers = typeof r.layers === 'object' && r.layers !== null ? (r.layers as Record<string, unknown>) : {};
  for (const { name } of LAYERS) if (typeof layers[name] === 'boolean') d.layers[name] = layers[name] as boolean;
  if (typeof r.follow === 'boolean') d.follow = r.follow;
  return d;
}

/** A stored layout made valid; null text, bad JSON or a non-object give the default layout. */
export function parseLayout(text: string | null): InterfaceLayout {
  let raw: unknown = null;
  try {
    raw = text ? JSON.parse(text) : null;
  } catch {
    raw = null;
  }
  const d = defaultLayout();
  if (typeof raw !== 'object' || raw === null) return d;
  const r = raw as Partial<Record<keyof InterfaceLayout, unknown>>;
  const views = Array.isArray(r.viewports) && r.viewports.length ? r.viewports.slice(0, MAX_VIEWPORTS).map(parseViewport) : d.viewports;
  return {
    tab: typeof r.tab === 'string' && /^[a-z][a-z-]{0,31}$/.test(r.tab) ? r.tab : d.tab,
    viewports: views,
    side_px: clampPx(r.side_px, SIDE_PX),
    data_px: clampPx(r.data_px, DATA_PX),
  };
}

export function loadLayout(storage: Pick<Storage, 'getItem'> | null): InterfaceLayout {
  try {
    return parseLayout(storage?.getItem(LAYOUT_KEY) ?? null);
  } catch {
    return defaultLayout();
  }
}

export function saveLayout(storage: Pick<Storage, 'setItem'> | null, layout: InterfaceLayout): void {
  try {
    storage?.setItem(LAYOUT_KEY, JSON.stringify(layout));
  } catch {
    // storage disabled or full: the layout holds for this page
  }
}

export function clearLayout(storage: Pick<Storage, 'removeItem'> | null): void {
  try {
    storage?.removeItem(LAYOUT_KEY);
  } catch {
    // nothing stored
  }
}

/**
 * A split handle: dragging it moves the split by the pointer's travel along `axis`, `sign` saying which
 * way grows it; `set` receives the clamped size, `done` is called when the drag ends (to save).
 */
export function splitHandle(el: HTMLElement, axis: 'x' | 'y', sign: 1 | -1, get: () => number, set: (px: number) => void, range: { min: number; max: number }, done: () => void): void {
  let from: { p: number; size: number; id: number } | null = null;
  el.addEventListener('pointerdown', (e) => {
    from = { p: axis === 'x' ? e.clientX : e.clientY, size: get(), id: e.pointerId };
    el.setPointerCapture(e.pointerId);
    e.preventDefault();
  });
  el.addEventListener('pointermove', (e) => {
    if (!from || from.id !== e.pointerId) return;
    const d = (axis === 'x' ? e.clientX : e.clientY) - from.p;
    set(Math.round(Math.min(range.max, Math.max(range.min, from.size + sign * d))));
  });
  const end = (e: PointerEvent): void => {
    if (from?.id !== e.pointerId) return;
    from = null;
    done();
  };
  el.addEventListener('pointerup', end);
  el.addEventListener('pointercancel', end);
}
