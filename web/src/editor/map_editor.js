// The map of the mission editor: an SVG over a plane (src/geo/projection.js: the mission's
// local metres, x east and y north, or, once the mission has a geodetic origin and the server
// a basemap, Web Mercator metres relative to the origin with the basemap under everything)
// with a grid of the local metres, a scale bar in ground metres, pan and zoom, and the
// drawing tools (workspace rectangle, search-area polygon, Gaussian cluster, uniform polygon
// cluster, agent start: the start of each aircraft of the team, team.js). The model stays in
// local metres (what the API takes): every shape (each aircraft's marker and sensor rings
// too) is drawn through the projection and every pointer position taken back through its
// exact inverse. It edits the model it is given in place and reports each change through
// ctx.changed(kind, index); kinds: geometry, add, remove, agent (index: the aircraft of the
// team), workspace (the rectangle or its search area, def.workspace.boundary).
//
// This file holds the map's frame: the toolbar, the SVG, the view (fit, zoom), the editor's
// state, render() and what the screen calls. The rest, each on that state:
//   map_tools.js         the tools' buttons, keys and hints
//   map_gestures.js      the pointer: press, drag and release of every tool, wheel, double-click
//   map_polygon_tool.js  the polygon and search-area tools (the vertices being clicked)
//   map_keys.js          the keys            map_touch.js  one finger and the pinch
//   map_layers.js        the drawing         map_basemap.js  the basemap and its button
//   map_plane.js         the plane and the conversions between local metres and pixels
//
// ctx: {model, layer() -> 'prior'|'truth', clusters() (the layer being edited),
//       inactive() (the other layer's clusters to draw faintly, or []), selected() -> index|null,
//       select(index|null), changed(kind, index), clustersEditable() -> bool,
//       activeAircraft() -> the aircraft the agent tool places, selectAircraft(i)}
import { el } from '../dom.js';
import { s } from './svg.js';
import { createView, toLocal, zoomAt, fitBox, resize } from './view.js';
import { boxOf } from './geometry.js';
import { aircraftCount, aircraftParams } from './team.js';
import { TOOLS, HINTS } from './map_tools.js';
import { createPlane } from './map_plane.js';
import { createLayers } from './map_layers.js';
import { createBasemap } from './map_basemap.js';
import { createPolygonTool } from './map_polygon_tool.js';
import { createGestures } from './map_gestures.js';
import { createKeys } from './map_keys.js';
import { attachTouch } from './map_touch.js';

export function createMapEditor(ctx) {
  const view = createView();
  // The editor's state, shared by its tools (map_*.js).
  const st = {
    tool: 'select',
    drag: null, // the gesture in progress
    draft: null, // polygon vertices being clicked
    draftFor: null, // what the draft becomes: 'polygon' (a cluster) or 'area' (the search area)
    areaSelected: false, // the search area is selected (instead of a cluster)
    hover: null, // world point under the pointer
    spaceHeld: false,
    pointerInside: false,
    lastPress: { t: 0, x: 0, y: 0, count: 0 },
    placed: null, // the last polygon vertex tap: {pointerId, draft (its length before, or null)}
  };
  let fitted = false;
  let onFitted = null; // resolves `ready`
  const ready = new Promise((resolve) => { onFitted = resolve; });
  let toastTimer = null;

  const toolButtons = TOOLS.map((t) =>
    el('button', {
      type: 'button', class: 'tool', dataset: { tool: t.id }, title: t.title, 'aria-pressed': 'false',
      onclick: () => setTool(t.id),
    }, t.label, el('kbd', {}, t.key.toUpperCase())));
  const hint = el('span', { class: 'map-hint muted' });
  const toolbar = el('div', { class: 'map-toolbar', role: 'toolbar', 'aria-label': 'Map tools' },
    toolButtons,
    el('span', { class: 'sep' }),
    el('button', { type: 'button', title: 'Fit the workspace and clusters (F)', dataset: { action: 'fit' }, onclick: () => fit() }, 'Fit'),
    el('button', { type: 'button', title: 'Zoom in (+)', 'aria-label': 'Zoom in', onclick: () => zoomCentre(1.25) }, '+'),
    el('button', { type: 'button', title: 'Zoom out (-)', 'aria-label': 'Zoom out', onclick: () => zoomCentre(0.8) }, '\u2212'),
    hint);

  const svg = s('svg', { class: 'editor-map', 'data-testid': 'editor-map', role: 'application', 'aria-label': 'Mission map (metres, x east, y north)' });
  const readout = el('div', { class: 'map-readout', 'data-testid': 'cursor-readout', hidden: true });
  const toast = el('div', { class: 'map-toast', role: 'status', 'aria-live': 'polite', hidden: true });
  const stage = el('div', { class: 'map-stage' }, svg, readout, toast);
  const element = el('div', { class: 'map-wrap' }, toolbar, stage);

  function message(text) {
    toast.textContent = text;
    toast.hidden = false;
    clearTimeout(toastTimer);
    toastTimer = setTimeout(() => { toast.hidden = true; }, 4000);
  }

  function setTool(id) {
    if (st.draft && id !== st.draftFor) st.draft = null;
    st.tool = id;
    for (const b of toolButtons) b.setAttribute('aria-pressed', String(b.dataset.tool === id));
    hint.textContent = HINTS[id];
    hint.title = HINTS[id];
    svg.dataset.tool = id;
    render();
  }

  const ws = () => ctx.model.def.workspace ?? { width: 1216, height: 1230 };
  const agentStart = (i = 0) => aircraftParams(ctx.model, i)?.start ?? [600, 600];
  const boundary = () => (ctx.model.def.workspace?.boundary?.length ? ctx.model.def.workspace.boundary : null);

  function localOf(e) {
    const r = svg.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }
  const plane = createPlane(ctx, view);
  const { proj, toPx, fromPx } = plane;

  // Bounds of everything there is to see: the workspace, the clusters, the agent.
  function bounds() {
    const w = ws();
    let b = [Math.min(0, w.width), Math.min(0, w.height), Math.max(0, w.width), Math.max(0, w.height)];
    const add = ([x, y]) => { b = [Math.min(b[0], x), Math.min(b[1], y), Math.max(b[2], x), Math.max(b[3], y)]; };
    for (const c of [...ctx.clusters(), ...ctx.inactive()]) {
      const sp = c.spatial;
      if (sp?.type === 'gaussian' && c.axes) {
        const r = 2 * Math.max(c.axes.s1, c.axes.s2);
        add([sp.mean[0] - r, sp.mean[1] - r]);
        add([sp.mean[0] + r, sp.mean[1] + r]);
      } else if (sp?.type === 'uniform_polygon') sp.vertices.forEach(add);
    }
    boundary()?.forEach(add);
    for (let i = 0; i < aircraftCount(ctx.model); ++i) add(agentStart(i));
    return b;
  }

  // The bounds in the plane.
  function planeBounds() {
    plane.sync();
    const [x0, y0, x1, y1] = bounds();
    return boxOf(proj().path([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]));
  }

  function fit() {
    fitBox(view, planeBounds());
    render();
  }

  function zoomCentre(f) {
    zoomAt(view, f, view.w / 2, view.h / 2);
    render();
  }

  // The tools (map_*.js) and the layers, on the editor's state and helpers.
  const ed = { ctx, view, st, svg, readout, toast, toolbar, hint, plane, ws, agentStart, boundary, localOf, render, message, setTool, fit, zoomCentre };
  const { gridLayer, scaleBar, workspaceLayer, areaLayer, areaHandles, clusterShape, handlesOf, agentLayer, draftLayer } = createLayers(ed);
  const basemap = createBasemap(ed);
  const polygonTool = createPolygonTool(ed);
  const { onPointerDown, onPointerMove, onPointerUp, onWheel, onDblClick } = createGestures(ed, polygonTool);
  const { onKeyDown, onKeyUp } = createKeys(ed, polygonTool);

  // ---- drawing ------------------------------------------------------------------------

  function render() {
    if (view.w <= 0) return;
    plane.sync();
    const list = ctx.clusters();
    const truthLayer = ctx.layer() === 'truth';
    const sel = ctx.selected();
    // A cluster selected (here or in the panel) or no search area: the area is not selected.
    if (sel !== null || !boundary()) st.areaSelected = false;
    const nodes = [s('rect', { x: 0, y: 0, width: view.w, height: view.h, class: 'ground' }), basemap.layer(), workspaceLayer(), gridLayer(), areaLayer()];
    const ghosts = s('g', { class: 'ghosts' });
    ctx.inactive().forEach((c, i) => ghosts.append(clusterShape(c, i, { active: false, truth: !truthLayer, selected: false })));
    const active = s('g', { class: 'clusters' });
    list.forEach((c, i) => active.append(clusterShape(c, i, { active: true, truth: truthLayer, selected: i === sel })));
    for (let i = 0; i < aircraftCount(ctx.model); ++i) nodes.push(agentLayer(i));
    nodes.push(ghosts, active);
    if (sel !== null && list[sel] && !st.draft && st.tool !== 'pan') nodes.push(handlesOf(list[sel]));
    if (st.areaSelected && !st.draft && st.tool !== 'pan') nodes.push(areaHandles());
    nodes.push(draftLayer(), scaleBar());
    svg.replaceChildren(...nodes);
    svg.dataset.world = JSON.stringify({ k: view.k, x0: view.x0, y0: view.y0 });
    svg.dataset.plane = proj().mercator ? 'mercator' : 'metric';
  }

  // ---- gestures -----------------------------------------------------------------------

  attachTouch(ed); // first: a pinch stops the listeners below while two fingers are down
  svg.setAttribute('tabindex', '0');
  svg.addEventListener('pointerdown', onPointerDown);
  svg.addEventListener('pointermove', onPointerMove);
  svg.addEventListener('pointerup', onPointerUp);
  svg.addEventListener('pointercancel', onPointerUp);
  svg.addEventListener('wheel', onWheel, { passive: false });
  svg.addEventListener('dblclick', onDblClick);
  svg.addEventListener('contextmenu', (e) => e.preventDefault());
  svg.addEventListener('pointerenter', () => { st.pointerInside = true; });
  svg.addEventListener('pointerleave', () => { st.pointerInside = false; st.hover = null; readout.hidden = true; if (st.draft) render(); });
  window.addEventListener('keydown', onKeyDown);
  window.addEventListener('keyup', onKeyUp);

  const observer = new ResizeObserver(() => {
    const r = stage.getBoundingClientRect();
    if (r.width <= 0 || r.height <= 0) return;
    resize(view, r.width, r.height);
    svg.setAttribute('width', r.width);
    svg.setAttribute('height', r.height);
    if (!fitted) {
      fitted = true;
      fitBox(view, planeBounds());
      onFitted(); // `ready`'s callbacks run after this callback, so after the render below
    }
    render();
  });
  observer.observe(stage);
  setTool('select');

  return {
    element,
    // Resolves once the map has its size and its first fit (toScreen means what is drawn).
    ready,
    render,
    fit,
    setTool,
    message,
    tool: () => st.tool,
    // World [x, y] (local metres) -> client pixel coordinates.
    toScreen([x, y]) {
      const r = svg.getBoundingClientRect();
      const [px, py] = toPx([x, y]);
      return [r.left + px, r.top + py];
    },
    toWorld([cx, cy]) {
      const r = svg.getBoundingClientRect();
      return fromPx([cx - r.left, cy - r.top]);
    },
    // A latitude and longitude -> client pixel coordinates (with an origin).
    latLonToScreen(lat, lon) {
      const pr = proj();
      if (!pr.frame) return null;
      const r = svg.getBoundingClientRect();
      const [px, py] = toLocal(view, pr.fromLatLon(lat, lon));
      return [r.left + px, r.top + py];
    },
    plane: () => (proj().mercator ? 'mercator' : 'metric'),
    destroy() {
      basemap.destroy();
      observer.disconnect();
      clearTimeout(toastTimer);
      window.removeEventListener('keydown', onKeyDown);
      window.removeEventListener('keyup', onKeyUp);
    },
  };
}
