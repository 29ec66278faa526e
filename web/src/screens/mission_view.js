// Placeholder until the screen lands.
import { el } from '../dom.js';
export function mountMissionView(root) {
  root.append(el('p', {}, 'mission_view'));
  return () => {};
}
