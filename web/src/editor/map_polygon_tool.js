// The polygon and search-area tools of the editor map: the vertices being clicked (the draft),
// the click that closes them into a uniform-polygon cluster or the search area (a polygon that
// is not simple is refused), the search area's vertices kept at x, y >= 0 and the workspace
// grown to contain them, and the search area cleared.
import { boxOf, polygonProblem } from './geometry.js';
import { DEFAULTS, freshName, newPolygon } from './model.js';
import { nonNegative } from './map_plane.js';

const MAX_AREA_VERTICES = 10000; // the API's limit on workspace.boundary

export function createPolygonTool(ed) {
  const { ctx, st, toast, render, message } = ed;
  const { toPx, snapped } = ed.plane;

  // Closes the polygon being clicked: a uniform-polygon cluster or the search area.
  function closeDraft() {
    if (!st.draft) return;
    const problem = polygonProblem(st.draft);
    if (problem) {
      message(`${st.draftFor === 'area' ? 'Search area' : 'Polygon'} refused: ${problem}. Keep clicking, Backspace removes the last vertex, Esc cancels.`);
      return;
    }
    const vertices = st.draft;
    const kind = st.draftFor;
    st.draft = null;
    toast.hidden = true;
    if (kind === 'area') {
      setBoundary(vertices);
    } else {
      const list = ctx.clusters();
      list.push(newPolygon(freshName(list), vertices));
      ctx.select(list.length - 1);
      ctx.changed('add', list.length - 1);
    }
    render();
  }

  // Grows the rectangle (anchored at the origin) to contain the vertices: the API wants
  // every search-area vertex in [0, width] x [0, height]. Returns whether it grew.
  function growTo(vertices) {
    const w = ctx.model.def.workspace ?? (ctx.model.def.workspace = {});
    const [, , xmax, ymax] = boxOf(vertices);
    const width = w.width ?? DEFAULTS.workspace.width;
    const height = w.height ?? DEFAULTS.workspace.height;
    if (width >= xmax && height >= ymax) return false;
    w.width = Math.max(width, xmax);
    w.height = Math.max(height, ymax);
    return true;
  }

  function setBoundary(vertices) {
    const w = ctx.model.def.workspace ?? (ctx.model.def.workspace = {});
    w.boundary = vertices.map(([x, y]) => [x, y]);
    if (growTo(w.boundary)) message(`The workspace grew to ${+w.width.toFixed(1)} \u00d7 ${+w.height.toFixed(1)} m to contain the search area.`);
    st.areaSelected = ctx.selected() === null;
    ctx.changed('workspace');
  }

  function clearArea() {
    const w = ctx.model.def.workspace;
    if (!w?.boundary) return;
    delete w.boundary;
    st.areaSelected = false;
    ctx.changed('workspace');
    render();
  }

  // The draft's vertex at world point p: snapped, and for the search area at x, y >= 0
  // (the operator is told when a vertex was moved onto the axis).
  function draftPoint(p) {
    const q = snapped(p);
    if (st.draftFor !== 'area' || (q[0] >= 0 && q[1] >= 0)) return q;
    message('The search area stays at x, y \u2265 0 (the workspace is anchored at the origin): the vertex was moved onto the axis.');
    return nonNegative(q);
  }

  // A click of the polygon or search-area tool: the first vertex, the next, or the click
  // that closes (a double-click, or a click on the first vertex).
  function clickVertex(kind, local, p, count) {
    if (!st.draft) {
      if (count > 1) return; // the rest of the double-click that closed the last polygon
      st.draftFor = kind;
      st.draft = [draftPoint(p)];
      ctx.select(null);
      st.areaSelected = false;
      return;
    }
    const [fx, fy] = toPx(st.draft[0]);
    const last = st.draft[st.draft.length - 1];
    const [lx, ly] = toPx(last);
    if (count > 1 || (st.draft.length >= 3 && Math.hypot(local[0] - fx, local[1] - fy) < 8)) return closeDraft();
    if (Math.hypot(local[0] - lx, local[1] - ly) < 3) return;
    if (st.draftFor === 'area' && st.draft.length >= MAX_AREA_VERTICES) return message(`A search area has at most ${MAX_AREA_VERTICES} vertices: close it (Enter).`);
    const q = draftPoint(p);
    if (q[0] !== last[0] || q[1] !== last[1]) st.draft.push(q); // two clicks west of the axis
  }

  return { clickVertex, closeDraft, clearArea, growTo };
}
