// A task's form, generated from its parameter schema (`tasks::registry::TaskSpec`): one field per
// parameter with its unit and allowed range, the default (or the setting the default comes from) as
// the placeholder. The core validates again on add; the hints here only save a round trip.
import { hIn } from '../dom';

// The schema's types are declared from the Rust structs (core/rust-types/, via core/types.ts).
export type { ParamKind, ParamSpec, TaskSpec } from '../../core/types';
import type { ParamSpec, TaskSpec } from '../../core/types';

/** The allowed values as text, e.g. "20 – 500 mm/s", "square | circle", "≥ 1 point". */
export function allowedText(p: ParamSpec): string {
  switch (p.kind.type) {
    case 'number':
      return `${p.kind.min} – ${p.kind.max}${p.unit ? ` ${p.unit}` : ''}`;
    case 'choice':
      return p.kind.choices.join(' | ');
    case 'points':
      return `at least ${p.kind.min_points} point${p.kind.min_points === 1 ? '' : 's'} x_mm,y_mm;…`;
  }
}

/** What an empty field means: the fixed default, the current value of a setting, or "required". */
export function placeholderText(p: ParamSpec, settingValue: (key: string) => unknown): string {
  if (p.default) return `default ${p.default}`;
  if (p.default_setting) {
    const v = settingValue(p.default_setting);
    return v === undefined ? `from ${p.default_setting}` : `${String(v)} (from ${p.default_setting})`;
  }
  if (p.kind.type === 'points') return 'the viewport’s nav points';
  return 'required';
}

/** A quick check of one field against its schema; null when fine (empty = default). */
export function checkField(p: ParamSpec, text: string): string | null {
  const t = text.trim();
  if (!t) return null;
  if (p.kind.type === 'number') {
    const v = Number(t);
    if (!Number.isFinite(v)) return `${p.name}: "${t}" is not a number`;
    if (v < p.kind.min || v > p.kind.max) return `${p.name}: ${t} is outside ${allowedText(p)}`;
  } else if (p.kind.type === 'choice') {
    if (!p.kind.choices.includes(t)) return `${p.name}: "${t}" is not one of ${allowedText(p)}`;
  } else {
    const bad = t.split(';').map((s) => s.trim()).filter(Boolean).findIndex((s) => !/^-?[\d.eE+-]+\s*,\s*-?[\d.eE+-]+$/.test(s));
    if (bad >= 0) return `${p.name}: point ${bad + 1} is not x_mm,y_mm`;
  }
  return null;
}

/**
 * The parameters to send: filled fields as text, empty ones left out (the core's default), and an
 * empty points field filled from the viewport's nav points.
 */
export function formParams(spec: TaskSpec, fields: Record<string, string>, navPoints: [number, number][]): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const p of spec.params) {
    const t = (fields[p.name] ?? '').trim();
    if (t) out[p.name] = t;
    else if (p.kind.type === 'points' && navPoints.length) out[p.name] = navPoints.map(([x, y]) => [Math.round(x), Math.round(y)]);
  }
  return out;
}

/** Builds the form's fields into `host`; returns a reader of the current texts. */
export function buildForm(
  doc: Document,
  host: HTMLElement,
  spec: TaskSpec,
  settingValue: (key: string) => unknown,
): { read(): Record<string, string>; check(): string | null } {
  host.replaceChildren();
  const inputs = new Map<string, HTMLInputElement | HTMLSelectElement>();
  for (const p of spec.params) {
    const row = hIn(doc, 'label');
    row.className = 'ed-field';
    row.title = p.description;
    const name = hIn(doc, 'span');
    name.className = 'ed-name';
    name.textContent = p.name;
    let input: HTMLInputElement | HTMLSelectElement;
    if (p.kind.type === 'choice') {
      const sel = hIn(doc, 'select');
      for (const c of p.kind.choices) sel.add(new Option(c, c, c === p.default, c === p.default));
      input = sel;
    } else {
      const i = hIn(doc, 'input');
      i.type = p.kind.type === 'number' ? 'number' : 'text';
      if (p.kind.type === 'number') {
        i.min = String(p.kind.min);
        i.max = String(p.kind.max);
        i.step = 'any';
      }
      i.placeholder = placeholderText(p, settingValue);
      input = i;
    }
    input.dataset.param = p.name;
    input.setAttribute('aria-label', `${spec.name} ${p.name}`);
    const hint = hIn(doc, 'span');
    hint.className = 'ed-hint';
    hint.textContent = allowedText(p);
    row.append(name, input, hint);
    host.append(row);
    inputs.set(p.name, input);
  }
  const read = (): Record<string, string> => Object.fromEntries([...inputs].map(([k, i]) => [k, i.value]));
  return {
    read,
    check: () => {
      const f = read();
      for (const p of spec.params) {
        const e = checkField(p, f[p.name] ?? '');
        if (e) return e;
      }
      return null;
    },
  };
}
