// The Settings Editor (report 5.3.8.4): every setting of the core's schema, grouped and searchable, one
// field per setting with its unit and allowed range (a colour picker for colours) and when a change
// takes effect (at once, or at the next connect); a refused value shows the core's message beside the
// field and changes nothing. Reset per key and for all; export and import (JSON or report KEY=VALUE).
import { filterSettings, groupSettings, message, settle, type SettingSpec, type SettingsStore } from './settings-store';
import { btn, hIn, named } from '../dom';

export class SettingsEditor {
  readonly root: HTMLElement;
  private readonly body: HTMLElement;
  private readonly search: HTMLInputElement;
  private readonly status: HTMLElement;
  private readonly importBox: HTMLTextAreaElement;
  private readonly rows = new Map<string, { input: HTMLInputElement | HTMLSelectElement; error: HTMLElement; row: HTMLElement }>();

  constructor(private readonly doc: Document, private readonly store: SettingsStore) {
    this.root = hIn(doc, 'details', { class: 'ed-settings' });
    this.root.id = 'settings-editor';
    const summary = hIn(doc, 'summary', {}, 'Settings Editor');
    this.search = hIn(doc, 'input');
    this.search.type = 'search';
    this.search.placeholder = 'Search settings (key, report name, description)…';
    this.search.setAttribute('aria-label', 'Search settings');
    this.search.addEventListener('input', () => this.filter());
    this.body = hIn(doc, 'div', { class: 'ed-settings-body' });
    this.status = hIn(doc, 'div', { class: 'ed-status' });
    this.status.id = 'settings-status';
    this.status.setAttribute('role', 'status');
    this.importBox = hIn(doc, 'textarea');
    this.importBox.rows = 3;
    this.importBox.placeholder = 'Paste settings JSON or report-style KEY=VALUE lines, then Import';
    this.importBox.setAttribute('aria-label', 'Settings to import');
    const file = hIn(doc, 'input');
    file.type = 'file';
    file.accept = '.json,.config,.txt,.cfg';
    file.setAttribute('aria-label', 'Import settings file');
    file.addEventListener('change', async () => {
      const f = file.files?.[0];
      if (f) this.importText(await f.text(), f.name);
      file.value = '';
    });
    const actions = hIn(doc, 'div', { class: 'row' });
    actions.append(
      btn('Reset all', () => {
        this.store.resetAll();
        this.say('Every setting is back to its default.', false);
      }, { id: 'settings-reset-all' }, doc),
      btn('Export JSON', () => this.download('emss-settings.json', this.store.exportJson(), 'application/json'), { id: 'settings-export-json' }, doc),
      btn('Export KEY=VALUE', () => this.download('emssCore.config', this.store.exportKeyValues(), 'text/plain'), { id: 'settings-export-kv' }, doc),
    );
    const importRow = hIn(doc, 'div', { class: 'row' });
    importRow.append(btn('Import', () => this.importText(this.importBox.value, 'the pasted text'), { id: 'settings-import' }, doc), file);
    this.root.append(summary, this.search, this.body, actions, this.importBox, importRow, this.status);
    this.build();
    store.onChange((changed) => {
      for (const k of Object.keys(changed)) this.showValue(k);
    });
    if (store.loadNotes.length) this.say(store.loadNotes.join(' '), true);
  }

  private build(): void {
    const doc = this.doc;
    for (const [group, specs] of groupSettings(this.store.schema)) {
      const box = hIn(doc, 'details');
      box.className = 'ed-group';
      box.dataset.group = group;
      const sum = hIn(doc, 'summary');
      sum.textContent = `${group} (${specs.length})`;
      box.append(sum);
      for (const s of specs) box.append(this.row(s));
      this.body.append(box);
    }
  }

  private row(s: SettingSpec): HTMLElement {
    const doc = this.doc;
    const row = hIn(doc, 'div');
    row.className = 'ed-setting';
    row.dataset.key = s.key;
    const name = hIn(doc, 'span');
    name.className = 'ed-name';
    name.textContent = s.key.slice(s.group.length + 1) || s.key;
    name.title = `${s.key}${s.report_name ? ` (report: ${s.report_name})` : ''}\n${s.description}`;
    let input: HTMLInputElement | HTMLSelectElement;
    if (s.kind.type === 'bool') {
      const box = hIn(doc, 'input');
      box.type = 'checkbox';
      input = box;
    } else if (s.kind.type === 'choice') {
      const sel = hIn(doc, 'select');
      for (const c of s.kind.choices) sel.add(new Option(c, c));
      input = sel;
    } else if (s.kind.type === 'color') {
      const c = hIn(doc, 'input');
      c.type = 'color';
      input = c;
    } else if (s.kind.type === 'pose') {
      // Three numbers with commas, or empty: a text field the core validates (its allowed text beside it).
      const t = hIn(doc, 'input', { type: 'text', placeholder: 'x_mm,y_mm,heading_deg (empty: not set)' });
      t.inputMode = 'text';
      t.spellcheck = false;
      input = t;
    } else {
      const t = hIn(doc, 'input');
      t.type = 'text';
      t.inputMode = 'decimal';
      input = t;
    }
    input.setAttribute('aria-label', s.key);
    input.dataset.setting = s.key;
    input.addEventListener('change', () => this.commit(s.key));
    const unit = hIn(doc, 'span');
    unit.className = 'ed-hint';
    unit.textContent = s.allowed;
    const applies = hIn(doc, 'span');
    applies.className = 'ed-applies';
    applies.dataset.applies = s.applies;
    applies.textContent = s.applies === 'now' ? 'now' : 'at connect';
    applies.title = s.applies === 'now'
      ? 'Takes effect at once: the running core uses the new value without reconnecting.'
      : 'Takes effect at the next connect: the core reads it only when it is created.';
    row.dataset.applies = s.applies;
    const reset = btn('↺', () => this.store.reset(s.key), named(`Reset ${s.key} to ${String(s.default)}`), doc);
    const error = hIn(doc, 'div');
    error.className = 'ed-error';
    error.setAttribute('role', 'alert');
    const desc = hIn(doc, 'div');
    desc.className = 'ed-desc';
    desc.textContent = s.description + (s.report_name ? ` — report: ${s.report_name}` : '');
    unit.append(' · ', applies);
    row.append(name, input, unit, reset, desc, error);
    this.rows.set(s.key, { input, error, row });
    this.showValue(s.key);
    return row;
  }

  private commit(key: string): void {
    const r = this.rows.get(key)!;
    const text = r.input instanceof HTMLInputElement && r.input.type === 'checkbox' ? String(r.input.checked) : r.input.value;
    settle(this.store.request(key, text), (res) => {
      if (!res.ok && res.declined) {
        this.showValue(key); // the old value stays
        this.say(res.error, false);
        return;
      }
      if (!res.ok) {
        r.error.textContent = res.error;
        r.row.dataset.invalid = 'true';
        return;
      }
      this.showValue(key);
    });
  }

  private showValue(key: string): void {
    const r = this.rows.get(key);
    if (!r) return;
    const v = this.store.value(key);
    if (r.input instanceof HTMLInputElement && r.input.type === 'checkbox') r.input.checked = v === true;
    else r.input.value = String(v ?? '');
    r.error.textContent = '';
    delete r.row.dataset.invalid;
    r.row.dataset.changed = String(this.store.isChanged(key));
  }

  private filter(): void {
    const shown = new Set(filterSettings(this.store.schema, this.search.value).map((s) => s.key));
    const searching = this.search.value.trim() !== '';
    for (const [key, r] of this.rows) r.row.hidden = !shown.has(key);
    for (const g of this.body.querySelectorAll<HTMLDetailsElement>('.ed-group')) {
      const any = [...g.querySelectorAll<HTMLElement>('.ed-setting')].some((e) => !e.hidden);
      g.hidden = !any;
      if (searching) g.open = any;
    }
  }

  /** Shows a setting (opens its group) and focuses it. */
  reveal(key: string): void {
    const r = this.rows.get(key);
    if (!r) return;
    (this.root as HTMLDetailsElement).open = true;
    (r.row.parentElement as HTMLDetailsElement).open = true;
    r.input.focus();
  }

  private importText(text: string, from: string): void {
    settle(this.store.requestImport(text), (res) => {
      if (res.ok) this.say(`Imported ${res.value} setting${res.value === 1 ? '' : 's'} from ${from}.`, false);
      else this.say(`Nothing was imported from ${from}: ${res.error}`, true);
    });
  }

  private download(name: string, text: string, type: string): void {
    try {
      const url = URL.createObjectURL(new Blob([text], { type }));
      const a = Object.assign(hIn(this.doc, 'a'), { href: url, download: name });
      a.click();
      setTimeout(() => URL.revokeObjectURL(url), 1000);
      this.say(`Exported ${name}.`, false);
    } catch (e) {
      this.say(`Export failed: ${message(e)}`, true);
    }
  }

  private say(text: string, error: boolean): void {
    this.status.textContent = text;
    this.status.dataset.error = String(error);
  }
}
