// Placeholder until the screen lands.
import { el } from '../dom.js';
export function mountNewMission(root) {
  root.append(el('p', {}, 'new_mission'));
  return () => {};
}
