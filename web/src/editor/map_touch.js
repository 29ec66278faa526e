// Touch: one finger is the mouse's left button (tap to place, drag handles, drag empty
// ground to pan with the select tool); a second finger turns the gesture into a pinch that
// zooms about the fingers' midpoint and pans with it. These listeners come first and stop
// the others while two fingers are down.
import { toWorld, MIN_K, MAX_K } from './view.js';
import { clamp } from './geometry.js';

export function attachTouch(ed) {
  const { ctx, view, st, svg, localOf, render } = ed;

  const touches = new Map(); // pointerId -> local [x, y]
  let pinch = null; // {d0, mid0 (world), k0}
  const pair = () => {
    const [a, b] = [...touches.values()];
    return { d: Math.hypot(a[0] - b[0], a[1] - b[1]) || 1, mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
  };
  svg.addEventListener('pointerdown', (e) => {
    if (e.pointerType !== 'touch') return;
    touches.set(e.pointerId, localOf(e));
    if (touches.size !== 2) return;
    e.stopImmediatePropagation();
    e.preventDefault();
    svg.setPointerCapture(e.pointerId);
    // the first finger's gesture gives way to the pinch: a Gaussian it was creating and a
    // vertex it placed are taken back
    if (st.drag?.kind === 'create') {
      ctx.clusters().splice(st.drag.i, 1);
      ctx.select(null);
      ctx.changed('remove', st.drag.i);
    }
    if (st.placed && touches.has(st.placed.pointerId)) {
      if (st.placed.draft === null) st.draft = null;
      else if (st.draft) st.draft.length = st.placed.draft;
    }
    st.placed = null;
    st.drag = null;
    svg.classList.remove('panning');
    const { d, mid } = pair();
    pinch = { d0: d, k0: view.k, world: toWorld(view, mid) };
  });
  svg.addEventListener('pointermove', (e) => {
    if (e.pointerType !== 'touch' || !touches.has(e.pointerId)) return;
    touches.set(e.pointerId, localOf(e));
    if (!pinch || touches.size < 2) return;
    e.stopImmediatePropagation();
    const { d, mid } = pair();
    view.k = clamp(pinch.k0 * (d / pinch.d0), MIN_K, MAX_K);
    view.x0 = pinch.world[0] - mid[0] / view.k;
    view.y0 = pinch.world[1] + mid[1] / view.k;
    render();
  });
  const touchEnd = (e) => {
    if (e.pointerType !== 'touch') return;
    touches.delete(e.pointerId);
    if (pinch) {
      e.stopImmediatePropagation();
      if (touches.size < 2) pinch = null;
    }
  };
  svg.addEventListener('pointerup', touchEnd);
  svg.addEventListener('pointercancel', touchEnd);
}
