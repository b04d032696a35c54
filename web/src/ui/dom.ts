// The one DOM helper of the app: pages, panels, editors and labs build their elements with it, so the
// code reads as a layout, not as createElement calls. `hIn` builds in a given document (a popped-out
// viewport's window has its own); `h` in the page's.
export type Attrs = Partial<Record<string, string>>;
export type Child = Node | string;

export function hIn<K extends keyof HTMLElementTagNameMap>(
  doc: Document,
  tag: K,
  attrs: Attrs = {},
  ...children: Child[]
): HTMLElementTagNameMap[K] {
  const e = doc.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) if (v !== undefined) e.setAttribute(k, v);
  e.append(...children);
  return e;
}

export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {}, ...children: Child[]): HTMLElementTagNameMap[K] {
  return hIn(document, tag, attrs, ...children);
}

export function labelled(text: string, control: HTMLElement): HTMLLabelElement {
  return hIn(control.ownerDocument, 'label', {}, text, control);
}

export function numberInput(value: number, min: number, max: number, step: number, aria: string): HTMLInputElement {
  return h('input', { type: 'number', value: String(value), min: String(min), max: String(max), step: String(step), 'aria-label': aria });
}

export function select(options: [string, string][], aria: string, value?: string): HTMLSelectElement {
  const s = h('select', { 'aria-label': aria });
  for (const [v, label] of options) s.add(new Option(label, v));
  if (value) s.value = value;
  return s;
}

export function btn(text: string, onClick: () => void, attrs: Attrs = {}, doc: Document = document): HTMLButtonElement {
  const b = hIn(doc, 'button', { type: 'button', ...attrs }, text);
  b.addEventListener('click', onClick);
  return b;
}

/** A tooltip that is also the control's accessible name, for buttons that show only a sign (↑ ↓ ✕ ↺). */
export function named(title: string): Attrs {
  return { title, 'aria-label': title };
}

/** A check box in its label, `change` called with the new state. */
export function checkbox(doc: Document, text: string, on: boolean, change: (on: boolean) => void): { label: HTMLLabelElement; box: HTMLInputElement } {
  const box = hIn(doc, 'input', { type: 'checkbox' });
  box.checked = on;
  box.addEventListener('change', () => change(box.checked));
  return { label: hIn(doc, 'label', {}, box, ` ${text}`), box };
}

/** Gives another window's document (a popped-out viewport's) the style sheets of this one: the rules are
 * copied, so they apply at once; a sheet whose rules cannot be read is linked by its absolute URL. */
export function copyStyleSheets(from: Document, to: Document): void {
  for (const sheet of Array.from(from.styleSheets)) {
    let text: string | null = null;
    try {
      text = Array.from(sheet.cssRules, (r) => r.cssText).join('\n');
    } catch {
      text = null; // not readable (another origin): link it instead
    }
    if (text !== null) to.head.append(hIn(to, 'style', {}, text));
    else if (sheet.href) to.head.append(hIn(to, 'link', { rel: 'stylesheet', href: sheet.href }));
  }
}
