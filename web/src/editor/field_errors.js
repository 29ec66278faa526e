// Field errors of the mission form, keyed by the JSON pointer the server names: each one is
// shown as <span class="field-error" data-pointer=P> beside the element carrying
// data-pointer=P (or the first one under P, e.g. /agent/start -> /agent/start/0, or its
// nearest ancestor), or in the banner when no element has it. An error goes away when a
// field it is related to (itself, an ancestor or a descendant) changes.
import { el } from '../dom.js';
import { covers, parents, related } from './pointer.js';

export function createFieldErrors({ root, banner }) {
  const errors = new Map(); // pointer -> detail

  const fields = () => [...root.querySelectorAll('[data-pointer]:not(.field-error)')].filter((n) => !n.closest('[hidden]'));

  function anchorFor(ptr, slots) {
    const all = fields();
    const inputs = all.filter((n) => /^(INPUT|SELECT|TEXTAREA)$/.test(n.tagName));
    const pick = (list, test) => list.find((n) => test(n.dataset.pointer));
    if (ptr !== '/' && ptr !== '') {
      const hit = pick(inputs, (p) => p === ptr) ?? pick(all, (p) => p === ptr) ??
        pick(inputs, (p) => covers(ptr, p)) ?? slots(ptr);
      if (hit) return hit;
      for (const up of parents(ptr)) {
        const h = pick(inputs, (p) => p === up) ?? pick(all, (p) => p === up);
        if (h) return h;
      }
    }
    return null;
  }

  // Shows every error; `slots(ptr)` may name a place for pointers without their own field.
  function place(slots = () => null) {
    for (const n of root.querySelectorAll('.field-error[data-pointer]')) n.remove();
    banner.replaceChildren();
    banner.hidden = true;
    for (const [ptr, detail] of errors) {
      const span = el('span', { class: 'field-error', 'data-pointer': ptr, role: 'alert' }, detail);
      const anchor = anchorFor(ptr, slots);
      if (!anchor) {
        banner.append(el('div', {}, span));
        banner.hidden = false;
        continue;
      }
      if (anchor.classList.contains('error-slot')) {
        anchor.append(span);
        continue;
      }
      const group = anchor.closest('.field-group') ?? anchor.closest('label') ?? anchor;
      group.after(span);
    }
  }

  return {
    set(ptr, detail) { errors.set(ptr || '/', detail); },
    has: () => errors.size > 0,
    all: () => [...errors.entries()],
    first: () => errors.keys().next().value,
    // Forgets the errors related to the changed field; true when one went away.
    clear(ptr) {
      let gone = false;
      for (const k of [...errors.keys()]) {
        if (ptr === undefined || (k !== '/' && related(k, ptr))) {
          errors.delete(k);
          gone = true;
        }
      }
      return gone;
    },
    place,
  };
}
