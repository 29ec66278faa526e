// The pointer gestures of the editor map's tools: a press picks a handle or a cluster (select),
// starts the workspace rectangle, a Gaussian's first axis, a vertex of the polygon or search-area
// tool (map_polygon_tool.js), the agent's start or a pan; a drag moves what it picked; a release
// puts back a vertex move that would make a polygon intersect itself. The pointer's position is
// read out in local metres (and latitude and longitude with an origin); the wheel zooms; a
// double-click closes the polygon being clicked.
import { toWorld, zoomAt } from './view.js';
import { boxOf, polygonProblem, snap } from './geometry.js';
import { freshName, newGaussian, setAxes } from './model.js';
import { aircraftCount, aircraftParams } from './team.js';
import { formatLatLon } from '../geo/lat_lon.js';
import { nonNegative } from './map_plane.js';

export function createGestures(ed, polygonTool) {
  const { ctx, view, st, svg, readout, localOf, agentStart, render, message } = ed;
  const { proj, fromPx, kGround, snapped } = ed.plane;
  const { clickVertex, closeDraft, growTo } = polygonTool;

  function pressCount(e) {
    const now = e.timeStamp;
    const near = Math.hypot(e.clientX - st.lastPress.x, e.clientY - st.lastPress.y) < 6;
    st.lastPress = { t: now, x: e.clientX, y: e.clientY, count: near && now - st.lastPress.t < 450 ? st.lastPress.count + 1 : 1 };
    return st.lastPress.count;
  }

  function clusterIndexAt(target) {
    const g = target.closest?.('[data-role="cluster"]');
    return g ? Number(g.dataset.index) : null;
  }

  function onPointerDown(e) {
    svg.focus({ preventScroll: true });
    const local = localOf(e);
    const p = fromPx(local);
    const count = pressCount(e);
    if (e.button === 1 || (e.button === 0 && (st.tool === 'pan' || st.spaceHeld))) {
      e.preventDefault();
      st.drag = { kind: 'pan', start: local, x0: view.x0, y0: view.y0 };
      svg.setPointerCapture(e.pointerId);
      svg.classList.add('panning');
      return;
    }
    if (e.button !== 0) return;
    e.preventDefault();
    const list = ctx.clusters();
    const sel = ctx.selected();
    const handle = e.target.closest?.('[data-handle]');
    if (handle && !st.draft) {
      const kind = handle.dataset.handle;
      if (kind === 'ws') st.drag = { kind: 'workspace' };
      else if (kind === 'center') st.drag = { kind: 'move', i: sel, start: p, orig: JSON.parse(JSON.stringify(list[sel].spatial)) };
      else if (kind === 'axis1' || kind === 'axis2') st.drag = { kind, i: sel };
      else if (kind === 'vertex') st.drag = { kind: 'vertex', i: sel, vi: Number(handle.dataset.vi), orig: list[sel].spatial.vertices.map((v) => [...v]) };
      else if (kind === 'area-vertex') {
        const w = ctx.model.def.workspace;
        st.drag = { kind, vi: Number(handle.dataset.vi), orig: w.boundary.map((v) => [...v]), ws: [w.width, w.height] };
      }
      svg.setPointerCapture(e.pointerId);
      return;
    }
    const editable = ctx.clustersEditable();
    if (st.tool === 'select') {
      const i = clusterIndexAt(e.target);
      if (i !== null) {
        ctx.select(i);
        const sp = list[i].spatial;
        if (sp.type === 'gaussian' || sp.type === 'uniform_polygon') st.drag = { kind: 'move', i, start: p, orig: JSON.parse(JSON.stringify(sp)) };
      } else if (e.target.closest?.('[data-role="agent"]')) {
        const ai = Number(e.target.closest('[data-role="agent"]').dataset.aircraft) || 0;
        ctx.selectAircraft?.(ai);
        st.drag = { kind: 'agent', i: ai, offset: [agentStart(ai)[0] - p[0], agentStart(ai)[1] - p[1]] };
      } else if (e.target.closest?.('[data-role="search-area"]')) {
        if (sel !== null) ctx.select(null);
        st.areaSelected = true;
      } else {
        if (sel !== null) ctx.select(null);
        st.areaSelected = false;
        st.drag = { kind: 'pan', start: local, x0: view.x0, y0: view.y0 };
        svg.classList.add('panning');
      }
      render();
    } else if (st.tool === 'workspace') {
      st.drag = { kind: 'workspace' };
      onDragMove(p, local);
    } else if (st.tool === 'gaussian') {
      if (!editable) return message('This mission draws its clusters per run: there are no clusters to edit.');
      const mean = snapped(p);
      list.push(newGaussian(freshName(list), mean, 50, 50, 0));
      const i = list.length - 1;
      ctx.select(i);
      ctx.changed('add', i);
      st.drag = { kind: 'create', i, start: local };
      render();
    } else if (st.tool === 'polygon' || st.tool === 'area') {
      if (st.tool === 'polygon' && !editable) return message('This mission draws its clusters per run: there are no clusters to edit.');
      st.placed = { pointerId: e.pointerId, draft: st.draft ? st.draft.length : null };
      clickVertex(st.tool, local, p, count);
      render();
      return;
    } else if (st.tool === 'agent') {
      st.drag = { kind: 'agent', i: Math.min(ctx.activeAircraft?.() ?? 0, aircraftCount(ctx.model) - 1), offset: [0, 0] };
      onDragMove(p, local);
    }
    if (st.drag) svg.setPointerCapture(e.pointerId);
  }

  function onDragMove(p, local) {
    const list = ctx.clusters();
    const q = snapped(p);
    switch (st.drag.kind) {
      case 'pan':
        view.x0 = st.drag.x0 - (local[0] - st.drag.start[0]) / view.k;
        view.y0 = st.drag.y0 + (local[1] - st.drag.start[1]) / view.k;
        break;
      case 'workspace': {
        // never smaller than the search area: the API wants it inside the rectangle
        const w = ctx.model.def.workspace ?? (ctx.model.def.workspace = {});
        const [, , bx, by] = w.boundary?.length ? boxOf(w.boundary) : [0, 0, 1, 1];
        w.width = Math.max(q[0], 1, bx);
        w.height = Math.max(q[1], 1, by);
        ctx.changed('workspace');
        break;
      }
      case 'area-vertex': {
        const w = ctx.model.def.workspace;
        w.boundary[st.drag.vi] = nonNegative(q);
        growTo(w.boundary);
        ctx.changed('workspace');
        break;
      }
      case 'agent': {
        const a = aircraftParams(ctx.model, st.drag.i);
        a.start = snapped([p[0] + st.drag.offset[0], p[1] + st.drag.offset[1]]);
        ctx.changed('agent', st.drag.i);
        break;
      }
      case 'move': {
        const c = list[st.drag.i];
        const dx = snap(p[0] - st.drag.start[0], kGround());
        const dy = snap(p[1] - st.drag.start[1], kGround());
        if (c.spatial.type === 'gaussian') c.spatial.mean = [st.drag.orig.mean[0] + dx, st.drag.orig.mean[1] + dy];
        else c.spatial.vertices = st.drag.orig.vertices.map(([x, y]) => [x + dx, y + dy]);
        ctx.changed('geometry', st.drag.i);
        break;
      }
      case 'create':
      case 'axis1':
      case 'axis2': {
        const c = list[st.drag.i];
        if (st.drag.kind === 'create' && Math.hypot(local[0] - st.drag.start[0], local[1] - st.drag.start[1]) < 4) return;
        const m = c.spatial.mean;
        const v = [p[0] - m[0], p[1] - m[1]];
        const len = Math.round((Math.hypot(v[0], v[1]) / 2) * 10) / 10;
        const dir = Math.atan2(v[1], v[0]);
        if (st.drag.kind === 'create') setAxes(c, { s1: len, s2: len / 2, angle: dir });
        else if (st.drag.kind === 'axis1') setAxes(c, { ...c.axes, s1: len, angle: dir });
        else setAxes(c, { ...c.axes, s2: len, angle: dir - Math.PI / 2 });
        ctx.changed('geometry', st.drag.i);
        break;
      }
      case 'vertex': {
        const c = list[st.drag.i];
        c.spatial.vertices[st.drag.vi] = q;
        ctx.changed('geometry', st.drag.i);
        break;
      }
      default:
    }
    render();
  }

  function onPointerMove(e) {
    const local = localOf(e);
    const p = fromPx(local);
    st.hover = p;
    readout.hidden = false;
    const pr = proj();
    const kg = kGround();
    const g = pr.frame ? pr.toLatLon(toWorld(view, local)) : null;
    readout.textContent = `x ${p[0].toFixed(kg > 5 ? 1 : 0)} m, y ${p[1].toFixed(kg > 5 ? 1 : 0)} m${g ? ` \u00b7 ${formatLatLon(g)}` : ''}`;
    if (g) {
      readout.dataset.lat = String(g.lat);
      readout.dataset.lon = String(g.lon);
    }
    if (st.drag) onDragMove(p, local);
    else if (st.draft) render();
  }

  function onPointerUp(e) {
    if (!st.drag) return;
    const d = st.drag;
    st.drag = null;
    svg.classList.remove('panning');
    if (svg.hasPointerCapture?.(e.pointerId)) svg.releasePointerCapture(e.pointerId);
    if (d.kind === 'vertex') {
      const c = ctx.clusters()[d.i];
      const problem = polygonProblem(c.spatial.vertices);
      if (problem) {
        c.spatial.vertices = d.orig;
        message(`Vertex move refused: ${problem}.`);
        ctx.changed('geometry', d.i);
        render();
      }
    } else if (d.kind === 'area-vertex') {
      const w = ctx.model.def.workspace;
      const problem = polygonProblem(w.boundary);
      if (problem) {
        w.boundary = d.orig;
        [w.width, w.height] = d.ws;
        message(`Search-area vertex move refused: ${problem}.`);
        ctx.changed('workspace');
        render();
      }
    }
  }

  function onWheel(e) {
    e.preventDefault();
    const [px, py] = localOf(e);
    const dy = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    zoomAt(view, Math.exp(-dy * 0.0015), px, py);
    render();
  }

  function onDblClick(e) {
    e.preventDefault();
    if (st.tool === st.draftFor && st.draft && st.draft.length >= 3) closeDraft();
  }

  return { onPointerDown, onPointerMove, onPointerUp, onWheel, onDblClick };
}
