// A small modal confirmation (a <dialog>): resolves true on OK, false on Cancel or Escape.
// Buttons: data-testid="confirm-ok" and data-testid="confirm-cancel".
import { el } from '../dom.js';

export function confirmDialog(title, text, okLabel = 'OK') {
  return new Promise((resolve) => {
    const ok = el('button', { type: 'button', class: 'danger', 'data-testid': 'confirm-ok' }, okLabel);
    const cancel = el('button', { type: 'button', 'data-testid': 'confirm-cancel' }, 'Cancel');
    const dlg = el('dialog', { class: 'mv-confirm' }, el('h2', {}, title), el('p', {}, text), el('menu', {}, cancel, ok));
    const done = (v) => {
      dlg.close();
      dlg.remove();
      resolve(v);
    };
    ok.addEventListener('click', () => done(true));
    cancel.addEventListener('click', () => done(false));
    dlg.addEventListener('cancel', (e) => {
      e.preventDefault();
      done(false);
    });
    document.body.append(dlg);
    dlg.showModal();
    cancel.focus();
  });
}
