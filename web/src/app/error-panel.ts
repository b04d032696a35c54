// A visible, readable failure instead of a blank page: what failed, why, and what to do about it.
import { h } from '../ui/dom';

export interface ErrorReport {
  title: string;
  error: unknown;
  /** One line telling the user what to try. */
  hint?: string;
}

export function errorMessage(error: unknown): string {
  if (error instanceof Error) return error.message;
  if (typeof error === 'string') return error;
  try {
    return JSON.stringify(error);
  } catch {
    return String(error);
  }
}

/** Replaces the host's content with an error panel; returns the panel element. */
export function renderError(host: HTMLElement, report: ErrorReport): HTMLElement {
  const panel = h(
    'div',
    { class: 'error-panel', role: 'alert' },
    h('h2', {}, report.title),
    h('pre', { class: 'error-message' }, errorMessage(report.error)),
  );
  if (report.hint) panel.append(h('p', { class: 'error-hint' }, report.hint));
  host.replaceChildren(panel);
  console.error(`[emss] ${report.title}:`, report.error);
  return panel;
}
