// A modal question in the page (not `window.confirm`, which blocks the page's animation frames and
// cannot be clicked by the e2e tests): resolves true on Confirm, false on Cancel or Escape.
import { hIn } from '../dom';

export interface ConfirmOptions {
  title: string;
  message: string;
  confirmLabel: string;
}

export function confirmDialog(doc: Document, o: ConfirmOptions): Promise<boolean> {
  const dialog = hIn(doc, 'dialog', { class: 'confirm-dialog', id: 'confirm-dialog', 'aria-labelledby': 'confirm-dialog-title' });
  const title = hIn(doc, 'h3', { id: 'confirm-dialog-title' }, o.title);
  const text = hIn(doc, 'p', { class: 'confirm-dialog-message' }, o.message);
  const yes = hIn(doc, 'button', { type: 'button', id: 'confirm-dialog-yes', class: 'danger' }, o.confirmLabel);
  const no = hIn(doc, 'button', { type: 'button', id: 'confirm-dialog-no' }, 'Cancel');
  dialog.append(title, text, hIn(doc, 'div', { class: 'row' }, no, yes));
  doc.body.append(dialog);
  return new Promise<boolean>((resolve) => {
    const done = (ok: boolean): void => {
      dialog.close();
      dialog.remove();
      resolve(ok);
    };
    yes.addEventListener('click', () => done(true));
    no.addEventListener('click', () => done(false));
    dialog.addEventListener('cancel', (e) => {
      e.preventDefault();
      done(false);
    });
    dialog.showModal();
    no.focus(); // the safe answer is the default
  });
}
