// Tiny DOM helpers so the page code reads as a layout, not as createElement calls.
export function h<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  props: Partial<Record<string, string>> = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) if (v !== undefined) e.setAttribute(k, v);
  e.append(...children);
  return e;
}

export function labelled(text: string, control: HTMLElement): HTMLLabelElement {
  return h('label', {}, text, control);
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

export function btn(text: string, onClick: () => void, props: Partial<Record<string, string>> = {}): HTMLButtonElement {
  const b = h('button', { type: 'button', ...props }, text);
  b.addEventListener('click', onClick);
  return b;
}
