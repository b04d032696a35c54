// A visible, readable failure instead of a blank page: what failed, why, and what to do about it.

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
  const panel = document.createElement('div');
  panel.className = 'error-panel';
  panel.setAttribute('role', 'alert');
  const h = document.createElement('h2');
  h.textContent = report.title;
  const msg = document.createElement('pre');
  msg.className = 'error-message';
  msg.textContent = errorMessage(report.error);
  panel.append(h, msg);
  if (report.hint) {
    const hint = document.createElement('p');
    hint.className = 'error-hint';
    hint.textContent = report.hint;
    panel.append(hint);
  }
  host.replaceChildren(panel);
  console.error(`[emss] ${report.title}:`, report.error);
  return panel;
}
