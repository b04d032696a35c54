// A newcomer's first minute: on the first visit an overlay points at Connect, the emulator, the
// joystick, the E-STOP and the Present view; once dismissed it never comes back (localStorage). The
// keyboard shortcuts are listed behind `?` at any time.
//
// Neither ever stands between the user and the E-STOP: the overlay's backdrop and highlight rings take
// no pointer events, its one card sits away from the E-STOP, and no key is swallowed (Space and Escape
// reach the driver's emergency stop as always; Escape also closes the shortcut list).
import { btn, h } from '../dom';

export const FIRST_VISIT_KEY = 'emss.first-visit.v1';

export interface Pointer {
  target: HTMLElement;
  title: string;
  text: string;
}

/** The shortcuts behind `?`: [keys, what they do]. */
export const SHORTCUTS: readonly [string, string][] = [
  ['Space, Esc', 'E-STOP: stop the robot (Esc also while typing in a field)'],
  ['↑ ↓ ← → or W A S D', 'drive (Fluid Drive), held; let go and the robot stops within 300 ms'],
  ['Gamepad: left stick, B', 'drive; E-STOP'],
  ['Mouse wheel, drag', 'zoom and pan a viewport (dragging ends Follow)'],
  ['Delete, right-click', 'remove a way point (viewport Nav Point tool, Spline Lab)'],
  ['?', 'show or hide this list'],
];

export function firstVisitSeen(storage: Pick<Storage, 'getItem'> | null): boolean {
  if (!storage) return true; // no storage: showing it at every load would be worse than never
  try {
    return storage.getItem(FIRST_VISIT_KEY) === 'dismissed';
  } catch {
    return true; // no storage: showing it at every load would be worse than never
  }
}

export function markFirstVisitSeen(storage: Pick<Storage, 'setItem'> | null): void {
  try {
    storage?.setItem(FIRST_VISIT_KEY, 'dismissed');
  } catch {
    // storage disabled: it is gone for this page
  }
}

/** The first-visit overlay; `show` does nothing once it was dismissed. */
export class FirstVisit {
  private overlay: HTMLElement | null = null;
  private readonly rings: HTMLElement[] = [];

  constructor(
    private readonly pointers: readonly Pointer[],
    private readonly storage: Storage | null,
  ) {}

  get shown(): boolean {
    return this.overlay !== null;
  }

  show(): void {
    if (this.overlay || firstVisitSeen(this.storage)) return;
    const list = h('ol', { class: 'first-visit-list' });
    this.pointers.forEach((p, i) => {
      list.append(h('li', {}, h('strong', {}, p.title), ` — ${p.text}`));
      const ring = h('div', { class: 'first-visit-ring', 'aria-hidden': 'true' }, h('span', { class: 'first-visit-number' }, String(i + 1)));
      this.rings.push(ring);
    });
    const card = h('section', { class: 'first-visit-card', id: 'first-visit', role: 'dialog', 'aria-label': 'Welcome to emss', 'aria-modal': 'false' },
      h('h3', {}, 'Welcome to emss'),
      h('p', {}, 'The page drives an iRobot Create — or, with no robot at hand, an emulated one on a real floor plan. Five things to know:'),
      list,
      h('p', { class: 'muted' }, 'The E-STOP button, Space and Escape work while this is shown. Press ? at any time for the keyboard shortcuts.'),
      h('div', { class: 'row' }, btn('Got it', () => this.dismiss(), { id: 'first-visit-dismiss' })),
    );
    this.overlay = h('div', { class: 'first-visit' }, ...this.rings, card);
    document.body.append(this.overlay);
    this.position();
    // The targets move while the page fills in (the editors load, a banner comes and goes, the side
    // column scrolls): the rings follow them on every frame while the overlay is up.
    const follow = (): void => {
      if (!this.overlay) return;
      this.position();
      requestAnimationFrame(follow);
    };
    requestAnimationFrame(follow);
  }

  dismiss(): void {
    markFirstVisitSeen(this.storage);
    this.overlay?.remove();
    this.overlay = null;
    this.rings.length = 0;
  }

  private position(): void {
    // Another page of the app is on screen (the Interface is hidden, not gone): so is the overlay.
    const away = this.pointers.every((p) => p.target.getClientRects().length === 0);
    if (this.overlay && this.overlay.hidden !== away) this.overlay.hidden = away;
    this.pointers.forEach((p, i) => {
      const ring = this.rings[i];
      if (!ring) return;
      const r = p.target.getBoundingClientRect();
      ring.hidden = r.width === 0 && r.height === 0; // a target not on screen (a hidden panel)
      Object.assign(ring.style, { left: `${r.left - 4}px`, top: `${r.top - 4}px`, width: `${r.width + 8}px`, height: `${r.height + 8}px` });
    });
  }
}

/** The shortcut list behind `?` (not while typing in a field, where `?` is a character). */
export class ShortcutHelp {
  readonly root: HTMLElement;

  constructor(win: Window) {
    const rows = SHORTCUTS.map(([k, what]) => h('tr', {}, h('th', {}, k), h('td', {}, what)));
    this.root = h('section', { class: 'shortcut-help', id: 'shortcut-help', role: 'dialog', 'aria-label': 'Keyboard shortcuts', hidden: '' },
      h('h3', {}, 'Keyboard shortcuts'),
      h('table', {}, h('tbody', {}, ...rows)),
      h('div', { class: 'row' }, btn('Close', () => (this.root.hidden = true), { id: 'shortcut-help-close' })),
    );
    win.document.body.append(this.root);
    win.addEventListener('keydown', (e) => {
      const t = e.target as HTMLElement | null;
      const typing = !!t && (/^(INPUT|SELECT|TEXTAREA)$/.test(t.tagName) && (t as HTMLInputElement).type !== 'checkbox' || t.isContentEditable);
      if (e.key === '?' && !typing) this.root.hidden = !this.root.hidden;
      else if (e.code === 'Escape') this.root.hidden = true; // the driver's E-STOP runs too: nothing is swallowed
    });
  }
}
