// Placeholder until the screen lands.
import { el } from '../dom.js';
export function mountMissions(root) {
  root.append(el('p', {}, 'missions'));
  return () => {};
}
