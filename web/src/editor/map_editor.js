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
// ctx: {model, layer() -> 'prior'|'truth', clusters() (the layer being edited),
//       inactive() (the other layer's clusters to draw faintly, or []), selected() -> index|null,
//       select(index|null), changed(kind, index), clustersEditable() -> bool,
//       activeAircraft() -> the aircraft the agent tool places, selectAircraft(i)}
import { el } from '../dom.js';
import { s } from './svg.js';
import { createView, toLocal, toWorld, zoomAt, fitBox, resize, MIN_K, MAX_K } from './view.js';
import { axesFromCov, boxOf, clamp, describeArea, formatMetres, niceStep, polygonProblem, snap } from './geometry.js';
import { DEFAULTS, freshName, newGaussian, newPolygon, setAxes } from './model.js';
import { aircraftColor, aircraftCount, aircraftName, aircraftParams, aircraftSensor } from './team.js';
import { projectionFor } from '../geo/projection.js';
import { circle, covEllipse } from '../view/geometry.js';
import { createTileSet } from '../view/tile_set.js';
import { formatLatLon } from '../geo/lat_lon.js';

export const TOOLS = [
  { id: 'select', key: 'v', label: 'Select', title: 'Select / move (V): click a cluster to select it, drag it or its handles; drag empty ground to pan' },
  { id: 'workspace', key: 'w', label: 'Workspace', title: 'Workspace (W): drag out the rectangle [0, width] x [0, height]; it is anchored at the origin and never cuts the search area' },
  { id: 'area', key: 'a', label: 'Search area', title: 'Search area (A): click the vertices of the polygon the agent searches and the objects stay in (x, y >= 0); double-click, Enter or a click on the first vertex closes it (it replaces any earlier search area; the workspace grows to contain it); Backspace removes the last vertex; Esc cancels; select its outline and press Delete to remove it' },
  { id: 'gaussian', key: 'g', label: 'Gaussian', title: 'Gaussian cluster (G): press at the mean and drag out the first axis of the 2-sigma ellipse; the second axis has its own handle' },
  { id: 'polygon', key: 'p', label: 'Polygon', title: 'Uniform polygon cluster (P): click the vertices; double-click, Enter or a click on the first vertex closes; Backspace removes the last; Esc cancels' },
  { id: 'agent', key: 's', label: 'Agent', title: 'Agent start (S): click where the agent starts (inside the search area, if there is one); in a team, the aircraft chosen in the team list' },
  { id: 'pan', key: 'h', label: 'Pan', title: 'Pan (H): drag to move the map (or the middle button, or Space + drag, with any tool); wheel zooms' },
];

const HINTS = {
  select: 'Click a cluster to select it; drag it or its handles. Delete removes it.',
  workspace: 'Drag from anywhere: the workspace is [0, x] x [0, y] of the pointer.',
  gaussian: 'Press at the mean, drag out the first 2-sigma axis.',
  polygon: 'Click vertices; double-click or Enter closes, Esc cancels.',
  area: 'Click the search area\'s vertices; double-click or Enter closes, Esc cancels.',
  agent: 'Click where the agent starts.',
  pan: 'Drag to pan, wheel to zoom.',
};

const HANDLE_R = 6;
const MAX_AREA_VERTICES = 10000; // the API's limit on workspace.boundary

const isEditable = (t) => t && (t.isContentEditable || /^(INPUT|TEXTAREA|SELECT)$/.test(t.tagName));

export function createMapEditor(ctx) {
  const view = createView();
  let tool = 'select';
  let drag = null; // the gesture in progress
  let draft = null; // polygon vertices being clicked
  let draftFor = null; // what the draft becomes: 'polygon' (a cluster) or 'area' (the search area)
  let areaSelected = false; // the search area is selected (instead of a cluster)
  let hover = null; // world point under the pointer
  let spaceHeld = false;
  let pointerInside = false;
  let lastPress = { t: 0, x: 0, y: 0, count: 0 };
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
    if (draft && id !== draftFor) draft = null;
    tool = id;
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
  // The plane: the metric one, or Web Mercator once there are an origin and a basemap. When
  // it changes (a file sets the origin), the view keeps its centre and its ground scale.
  let plane = { key: '', proj: projectionFor(null) };
  function syncPlane() {
    const o = ctx.model.def.origin;
    const info = o ? ctx.basemap?.() ?? null : null;
    const key = o ? `${o.lat},${o.lon},${o.alt ?? 0}|${info ? 'mercator' : 'metric'}` : '';
    if (key === plane.key) return plane.proj;
    const before = plane.proj;
    const proj = projectionFor(o, Boolean(info));
    if (view.w > 0) {
      const centre = before.inverse(toWorld(view, [view.w / 2, view.h / 2]));
      const kg = view.k / before.metresPerUnit(toWorld(view, [view.w / 2, view.h / 2])[1]);
      const c = proj.forward(centre);
      view.k = clamp(kg * proj.metresPerUnit(c[1]), MIN_K, MAX_K);
      view.x0 = c[0] - view.w / 2 / view.k;
      view.y0 = c[1] + view.h / 2 / view.k;
    }
    plane = { key, proj };
    return proj;
  }
  const proj = () => plane.proj;
  // local metres -> SVG pixels, and back (exactly, through the projection's inverse)
  const toPx = (p) => toLocal(view, plane.proj.forward(p));
  const fromPx = (local) => plane.proj.inverse(toWorld(view, local));
  // an SVG path through the projected (densified) points
  const pathD = (pts, close) => `M${plane.proj.path(close ? [...pts, pts[0]] : pts).map((p) => toLocal(view, p).join(' ')).join('L')}${close ? 'Z' : ''}`;
  // screen pixels per ground metre at the view's centre
  const kGround = () => view.k / plane.proj.metresPerUnit(toWorld(view, [view.w / 2, view.h / 2])[1]);
  const worldOf = (e) => fromPx(localOf(e));
  const snapped = ([x, y]) => [snap(x, kGround()), snap(y, kGround())];
  // The workspace is anchored at the origin ([0, width] x [0, height]), so a search-area
  // vertex west or south of it is moved onto the axis.
  const nonNegative = ([x, y]) => [Math.max(x, 0), Math.max(y, 0)];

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
    syncPlane();
    const [x0, y0, x1, y1] = bounds();
    return boxOf(plane.proj.path([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]));
  }

  function fit() {
    fitBox(view, planeBounds());
    render();
  }

  function zoomCentre(f) {
    zoomAt(view, f, view.w / 2, view.h / 2);
    render();
  }

  // ---- drawing ------------------------------------------------------------------------

  function gridLayer() {
    if (proj().mercator) return projectedGrid();
    const g = s('g', { class: 'grid' });
    const step = niceStep(70 / view.k);
    const [xa, yb] = toWorld(view, [0, view.h]);
    const [xb, ya] = toWorld(view, [view.w, 0]);
    for (let x = Math.ceil(xa / step) * step; x <= xb; x += step) {
      const [px] = toLocal(view, [x, 0]);
      g.append(s('line', { x1: px, y1: 0, x2: px, y2: view.h, class: Math.abs(x) < step / 2 ? 'axis' : null }));
      g.append(s('text', { x: px + 3, y: 12, class: 'grid-label' }, +x.toFixed(6)));
    }
    for (let y = Math.ceil(yb / step) * step; y <= ya; y += step) {
      const [, py] = toLocal(view, [0, y]);
      g.append(s('line', { x1: 0, y1: py, x2: view.w, y2: py, class: Math.abs(y) < step / 2 ? 'axis' : null }));
      g.append(s('text', { x: 3, y: py - 3, class: 'grid-label' }, +y.toFixed(6)));
    }
    return g;
  }

  // The local metric grid on the Mercator plane: its lines through the view, each a projected
  // (slightly curved) path, labelled at the view's top and left edges.
  function projectedGrid() {
    const g = s('g', { class: 'grid', dataset: { plane: 'mercator' } });
    const step = niceStep(70 / kGround());
    const edge = [];
    for (let i = 0; i <= 8; ++i) {
      const f = i / 8;
      edge.push(fromPx([f * view.w, 0]), fromPx([f * view.w, view.h]), fromPx([0, f * view.h]), fromPx([view.w, f * view.h]));
    }
    const [xa, ya, xb, yb] = boxOf(edge.filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1])));
    if (!((xb - xa) / step < 400 && (yb - ya) / step < 400)) return g;
    for (let x = Math.ceil(xa / step) * step; x <= xb; x += step) {
      g.append(s('path', { d: pathD([[x, ya], [x, yb]]), class: Math.abs(x) < step / 2 ? 'axis' : null }));
      const [px] = toPx([x, fromPx([toPx([x, yb])[0], 0])[1]]);
      g.append(s('text', { x: px + 3, y: 12, class: 'grid-label' }, +x.toFixed(6)));
    }
    for (let y = Math.ceil(ya / step) * step; y <= yb; y += step) {
      g.append(s('path', { d: pathD([[xa, y], [xb, y]]), class: Math.abs(y) < step / 2 ? 'axis' : null }));
      const [, py] = toPx([fromPx([0, toPx([xa, y])[1]])[0], y]);
      g.append(s('text', { x: 3, y: py - 3, class: 'grid-label' }, +y.toFixed(6)));
    }
    return g;
  }

  function scaleBar() {
    const kg = kGround();
    const len = niceStep(90 / kg);
    const px = len * kg;
    const x = 12;
    const y = view.h - 12;
    // with an origin, the latitude and longitude of the map's centre beside the bar
    const pr = proj();
    const centre = pr.frame ? formatLatLon(pr.toLatLon(toWorld(view, [view.w / 2, view.h / 2]))) : null;
    return s('g', { class: 'scalebar', 'data-testid': 'scale-bar' },
      s('rect', { x: x - 4, y: y - 18, width: px + 8 + (centre ? 8 + 6.6 * centre.length : 0), height: 24, class: 'scalebar-bg' }),
      s('path', { d: `M${x} ${y - 6} V${y} H${x + px} V${y - 6}` }),
      s('text', { x: x + px / 2, y: y - 8, 'text-anchor': 'middle' }, formatMetres(len)),
      centre ? s('text', { x: x + px + 8, y: y - 2, class: 'scalebar-geo', 'data-testid': 'scale-latlon' }, centre) : null);
  }

  function workspaceLayer() {
    const w = ws();
    const [x0, y0] = toPx([0, w.height]);
    const [x1, y1] = toPx([w.width, 0]);
    const g = s('g', { class: 'workspace', 'data-testid': 'workspace' },
      proj().mercator ? s('path', { d: pathD([[0, 0], [w.width, 0], [w.width, w.height], [0, w.height]], true), class: 'ws-shape' })
        : s('rect', { x: Math.min(x0, x1), y: Math.min(y0, y1), width: Math.abs(x1 - x0), height: Math.abs(y1 - y0), class: 'ws-shape' }));
    g.append(s('text', { x: Math.min(x0, x1) + 6, y: Math.min(y0, y1) + 16, class: 'ws-label' },
      `workspace ${+(+w.width).toFixed(1)} \u00d7 ${+(+w.height).toFixed(1)} m${boundary() ? ` \u00b7 search area ${describeArea(boundary())}` : ''}${ctx.clustersEditable() ? '' : ' \u00b7 clusters drawn at random per run'}`));
    const [ox, oy] = toPx([0, 0]);
    g.append(s('circle', { cx: ox, cy: oy, r: 3, class: 'origin' }));
    g.append(s('text', { x: ox + 5, y: oy + 14, class: 'ws-label' }, '(0, 0)'));
    if (tool === 'select' || tool === 'workspace') {
      g.append(s('rect', { x: x1 - HANDLE_R, y: y0 - HANDLE_R, width: 2 * HANDLE_R, height: 2 * HANDLE_R, class: 'handle ws-handle', dataset: { handle: 'ws' } },
        s('title', {}, 'Drag to resize the workspace')));
    }
    return g;
  }

  // The search area: its outline, the rectangle outside it shaded (even-odd fill of the
  // rectangle and the polygon), and a wider invisible stroke to pick it by.
  function areaLayer() {
    const b = boundary();
    if (!b) return null;
    const w = ws();
    const ring = (pts) => pathD(pts, true);
    const outline = ring(b);
    return s('g', { class: `search-area${areaSelected ? ' selected' : ''}`, dataset: { role: 'search-area' } },
      s('path', { d: ring([[0, 0], [w.width, 0], [w.width, w.height], [0, w.height]]) + outline, class: 'outside', 'fill-rule': 'evenodd' }),
      s('path', { d: outline, class: 'outline', 'data-testid': 'search-area', dataset: { vertices: b.length } }),
      s('path', { d: outline, class: 'hit' }, s('title', {}, `Search area: ${describeArea(b)}`)));
  }

  function areaHandles() {
    const g = s('g', { class: 'handles area-handles' });
    boundary().forEach((v, vi) => {
      const [x, y] = toPx(v);
      g.append(s('circle', { cx: x, cy: y, r: HANDLE_R - 1, class: 'handle', dataset: { handle: 'area-vertex', vi } }, s('title', {}, `Search-area vertex ${vi}`)));
    });
    return g;
  }

  function clusterShape(c, i, { active, truth, selected }) {
    const sp = c.spatial ?? {};
    const cls = ['cl', truth ? 'truth' : 'prior', active ? 'active' : 'inactive', selected ? 'selected' : ''].join(' ');
    const attrs = { class: cls, dataset: { index: i, layer: truth ? 'truth' : 'prior', role: active ? 'cluster' : 'ghost' } };
    attrs['data-testid'] = truth ? 'truth-cluster' : 'cluster';
    const g = s('g', attrs);
    let labelAt = null;
    if (sp.type === 'gaussian') {
      const a = c.axes;
      const [cx, cy] = toPx(sp.mean);
      const deg = (-a.angle * 180) / Math.PI;
      if (proj().mercator) {
        // the 2- and 1-sigma ellipses of the ground, projected by their outline points
        const cov = sp.cov ?? [[a.s1 ** 2, 0], [0, a.s2 ** 2]];
        g.append(s('path', { d: pathD(covEllipse(sp.mean, cov, 2, 72)), class: 'shape' }));
        g.append(s('path', { d: pathD(covEllipse(sp.mean, cov, 1, 48)), class: 'inner' }));
      } else {
        g.append(s('ellipse', { cx, cy, rx: Math.max(2 * a.s1 * view.k, 1), ry: Math.max(2 * a.s2 * view.k, 1), transform: `rotate(${deg} ${cx} ${cy})`, class: 'shape' }));
        g.append(s('ellipse', { cx, cy, rx: Math.max(a.s1 * view.k, 0.5), ry: Math.max(a.s2 * view.k, 0.5), transform: `rotate(${deg} ${cx} ${cy})`, class: 'inner' }));
      }
      g.append(s('path', { d: `M${cx - 4} ${cy}H${cx + 4}M${cx} ${cy - 4}V${cy + 4}`, class: 'cross' }));
      labelAt = [cx, cy - 2 * Math.max(a.s1, a.s2) * kGround() - 6];
    } else if (sp.type === 'uniform_polygon') {
      const pts = sp.vertices.map((v) => toPx(v));
      g.append(s('path', { d: pathD(sp.vertices, true), class: 'shape' }));
      const top = pts.reduce((m, p) => (p[1] < m[1] ? p : m), pts[0]);
      labelAt = [pts.reduce((t, p) => t + p[0], 0) / pts.length, top[1] - 6];
    } else if (sp.type === 'grid') {
      const o = sp.origin ?? [0, 0];
      const cell = sp.cell ?? 10;
      const rows = sp.weights?.length ?? 0;
      const cols = sp.weights?.[0]?.length ?? 0;
      const [x0, y0] = toPx([o[0], o[1] + rows * cell]);
      const [x1, y1] = toPx([o[0] + cols * cell, o[1]]);
      const [gx1, gy1] = [o[0] + cols * cell, o[1] + rows * cell];
      g.append(proj().mercator ? s('path', { d: pathD([o, [gx1, o[1]], [gx1, gy1], [o[0], gy1]], true), class: 'shape' })
        : s('rect', { x: x0, y: y0, width: x1 - x0, height: y1 - y0, class: 'shape' }));
      labelAt = [(x0 + x1) / 2, y0 - 6];
    } else if (sp.type === 'mixture') {
      // Drawn as its Gaussian and polygon components (not editable here).
      for (const comp of sp.components ?? []) {
        const sub = clusterShape({ spatial: comp.spatial, axes: comp.spatial?.type === 'gaussian' ? axesFromCov(comp.spatial.cov) : undefined }, i, { active, truth, selected });
        for (const n of [...sub.childNodes]) if (n.tagName !== 'text') g.append(n);
      }
      const [cx, cy] = toPx(mixtureCentre(sp));
      labelAt = [cx, cy - 10];
    }
    if (labelAt && c.name !== undefined) g.append(s('text', { x: labelAt[0], y: labelAt[1], 'text-anchor': 'middle', class: 'cl-label' }, c.name || `cluster${i}`));
    return g;
  }

  function handlesOf(c) {
    const sp = c.spatial;
    const g = s('g', { class: 'handles' });
    if (sp.type === 'gaussian') {
      const a = c.axes;
      const u = [Math.cos(a.angle), Math.sin(a.angle)];
      const p1 = [sp.mean[0] + 2 * a.s1 * u[0], sp.mean[1] + 2 * a.s1 * u[1]];
      const p2 = [sp.mean[0] - 2 * a.s2 * u[1], sp.mean[1] + 2 * a.s2 * u[0]];
      const [cx, cy] = toPx(sp.mean);
      const [x1, y1] = toPx(p1);
      const [x2, y2] = toPx(p2);
      g.append(s('path', { d: `M${cx} ${cy}L${x1} ${y1}M${cx} ${cy}L${x2} ${y2}`, class: 'axis-line' }));
      g.append(s('rect', { x: cx - HANDLE_R, y: cy - HANDLE_R, width: 2 * HANDLE_R, height: 2 * HANDLE_R, class: 'handle', dataset: { handle: 'center' } }, s('title', {}, 'Move the mean')));
      g.append(s('circle', { cx: x1, cy: y1, r: HANDLE_R, class: 'handle axis1', dataset: { handle: 'axis1' } }, s('title', {}, 'First axis (2 sigma): length and rotation')));
      g.append(s('circle', { cx: x2, cy: y2, r: HANDLE_R, class: 'handle axis2', dataset: { handle: 'axis2' } }, s('title', {}, 'Second axis (2 sigma)')));
    } else if (sp.type === 'uniform_polygon') {
      sp.vertices.forEach((v, vi) => {
        const [x, y] = toPx(v);
        g.append(s('circle', { cx: x, cy: y, r: HANDLE_R - 1, class: 'handle', dataset: { handle: 'vertex', vi } }, s('title', {}, `Vertex ${vi}`)));
      });
    }
    return g;
  }

  // Aircraft i's start (the one agent's for i = 0): its marker, sensor rings and label; in a
  // team of more than one, in the aircraft's colour and named. Drawn through the projection
  // (on the Mercator plane the rings by their outline points).
  function agentLayer(i = 0) {
    const start = agentStart(i);
    const [x, y] = toPx(start);
    const sensor = aircraftSensor(ctx.model, i);
    const random = ctx.model.def.random_start && ctx.model.def.source !== 'live';
    const color = aircraftColor(ctx.model, i);
    const g = s('g', { class: `agent${random ? ' random' : ''}`, 'data-testid': i === 0 ? 'agent-start' : 'aircraft-start', dataset: { role: 'agent', aircraft: i } });
    const rout = Number(sensor.r_out) || 0;
    const rin = Number(sensor.r_in) || 0;
    const stroke = color ? `stroke: ${color}` : null;
    const ring = (r, cls) => (proj().mercator ? s('path', { d: pathD(circle(start, r, 72)), class: cls, style: stroke })
      : s('circle', { cx: x, cy: y, r: r * view.k, class: cls, style: stroke }));
    if (rout > 0) g.append(ring(rout, 'ring out'));
    if (rin > 0) g.append(ring(rin, 'ring in'));
    g.append(s('path', { d: `M${x} ${y - 9}L${x + 7} ${y + 6}L${x} ${y + 2}L${x - 7} ${y + 6}Z`, class: 'marker', style: color ? `fill: ${color}` : null }));
    const name = aircraftCount(ctx.model) > 1 ? aircraftName(ctx.model, i) : 'agent';
    g.append(s('text', { x: x + 10, y: y - 8, class: 'agent-label', style: color ? `fill: ${color}` : null }, random ? `${name} (random start)` : name));
    return g;
  }

  function draftLayer() {
    const g = s('g', { class: `draft${draftFor === 'area' ? ' area' : ''}` });
    if (!draft) return g;
    const pts = draft.map((v) => toPx(v));
    const next = hover && (draftFor === 'area' ? nonNegative(hover) : hover);
    const all = next ? [...draft, next] : draft;
    if (all.length > 1) g.append(s('path', { d: pathD(all) }));
    pts.forEach(([x, y], i) => g.append(s('circle', { cx: x, cy: y, r: i === 0 ? 6 : 4, class: i === 0 ? 'first' : null })));
    return g;
  }

  function render() {
    if (view.w <= 0) return;
    syncPlane();
    const list = ctx.clusters();
    const truthLayer = ctx.layer() === 'truth';
    const sel = ctx.selected();
    // A cluster selected (here or in the panel) or no search area: the area is not selected.
    if (sel !== null || !boundary()) areaSelected = false;
    const nodes = [s('rect', { x: 0, y: 0, width: view.w, height: view.h, class: 'ground' }), basemapLayer(), workspaceLayer(), gridLayer(), areaLayer()];
    const ghosts = s('g', { class: 'ghosts' });
    ctx.inactive().forEach((c, i) => ghosts.append(clusterShape(c, i, { active: false, truth: !truthLayer, selected: false })));
    const active = s('g', { class: 'clusters' });
    list.forEach((c, i) => active.append(clusterShape(c, i, { active: true, truth: truthLayer, selected: i === sel })));
    for (let i = 0; i < aircraftCount(ctx.model); ++i) nodes.push(agentLayer(i));
    nodes.push(ghosts, active);
    if (sel !== null && list[sel] && !draft && tool !== 'pan') nodes.push(handlesOf(list[sel]));
    if (areaSelected && !draft && tool !== 'pan') nodes.push(areaHandles());
    nodes.push(draftLayer(), scaleBar());
    svg.replaceChildren(...nodes);
    svg.dataset.world = JSON.stringify({ k: view.k, x0: view.x0, y0: view.y0 });
    svg.dataset.plane = proj().mercator ? 'mercator' : 'metric';
  }

  // The server's basemap under everything once the mission has an origin (and the server a
  // basemap; ctx.basemap() is its entry of /api/v1/basemaps or null): each tile an SVG image at
  // its exact bounds in the Mercator plane (tile_set.js).
  let tiles = null; // {key, set}
  let basemapOn = true;
  const basemapButton = el('button', { type: 'button', class: 'tool', hidden: true, 'aria-pressed': 'true', 'data-testid': 'editor-basemap',
    title: 'Show the basemap (the offline map of the ground) under the mission, or only the metric grid',
    onclick: () => { basemapOn = !basemapOn; basemapButton.setAttribute('aria-pressed', String(basemapOn)); render(); } }, 'Basemap');
  toolbar.insertBefore(basemapButton, hint);
  function basemapLayer() {
    const g = s('g', { class: 'basemap' });
    const o = ctx.model.def.origin;
    const info = ctx.basemap?.() ?? null;
    basemapButton.hidden = !(o && info);
    if (!o || !info) {
      svg.classList.remove('has-basemap');
      tiles?.set.destroy();
      tiles = null;
      return g;
    }
    const key = `${info.id}|${o.lat},${o.lon},${o.alt ?? 0}`;
    if (tiles?.key !== key) {
      tiles?.set.destroy();
      tiles = { key, set: createTileSet({ basemap: info, projection: proj(), onLoad: () => render() }) };
    }
    svg.classList.remove('has-basemap');
    if (!basemapOn) return g;
    const [wx0, wy1] = toWorld(view, [0, 0]);
    const [wx1, wy0] = toWorld(view, [view.w, view.h]);
    for (const e of tiles.set.visible([wx0, wy0, wx1, wy1], view.k)) {
      const [left, bottom, right, top] = e.bounds;
      const [x0, y0] = toLocal(view, [left, top]);
      const [x1, y1] = toLocal(view, [right, bottom]);
      g.append(s('image', { href: e.url, x: x0, y: y0, width: x1 - x0, height: y1 - y0, preserveAspectRatio: 'none' }));
    }
    g.dataset.tiles = String(g.childElementCount);
    svg.classList.toggle('has-basemap', g.childElementCount > 0);
    return g;
  }

  // ---- gestures -----------------------------------------------------------------------

  function pressCount(e) {
    const now = e.timeStamp;
    const near = Math.hypot(e.clientX - lastPress.x, e.clientY - lastPress.y) < 6;
    lastPress = { t: now, x: e.clientX, y: e.clientY, count: near && now - lastPress.t < 450 ? lastPress.count + 1 : 1 };
    return lastPress.count;
  }

  // Closes the polygon being clicked: a uniform-polygon cluster or the search area.
  function closeDraft() {
    if (!draft) return;
    const problem = polygonProblem(draft);
    if (problem) {
      message(`${draftFor === 'area' ? 'Search area' : 'Polygon'} refused: ${problem}. Keep clicking, Backspace removes the last vertex, Esc cancels.`);
      return;
    }
    const vertices = draft;
    const kind = draftFor;
    draft = null;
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
    areaSelected = ctx.selected() === null;
    ctx.changed('workspace');
  }

  function clearArea() {
    const w = ctx.model.def.workspace;
    if (!w?.boundary) return;
    delete w.boundary;
    areaSelected = false;
    ctx.changed('workspace');
    render();
  }

  // The draft's vertex at world point p: snapped, and for the search area at x, y >= 0
  // (the operator is told when a vertex was moved onto the axis).
  function draftPoint(p) {
    const q = snapped(p);
    if (draftFor !== 'area' || (q[0] >= 0 && q[1] >= 0)) return q;
    message('The search area stays at x, y \u2265 0 (the workspace is anchored at the origin): the vertex was moved onto the axis.');
    return nonNegative(q);
  }

  // A click of the polygon or search-area tool: the first vertex, the next, or the click
  // that closes (a double-click, or a click on the first vertex).
  function clickVertex(kind, local, p, count) {
    if (!draft) {
      if (count > 1) return; // the rest of the double-click that closed the last polygon
      draftFor = kind;
      draft = [draftPoint(p)];
      ctx.select(null);
      areaSelected = false;
      return;
    }
    const [fx, fy] = toPx(draft[0]);
    const last = draft[draft.length - 1];
    const [lx, ly] = toPx(last);
    if (count > 1 || (draft.length >= 3 && Math.hypot(local[0] - fx, local[1] - fy) < 8)) return closeDraft();
    if (Math.hypot(local[0] - lx, local[1] - ly) < 3) return;
    if (draftFor === 'area' && draft.length >= MAX_AREA_VERTICES) return message(`A search area has at most ${MAX_AREA_VERTICES} vertices: close it (Enter).`);
    const q = draftPoint(p);
    if (q[0] !== last[0] || q[1] !== last[1]) draft.push(q); // two clicks west of the axis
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
    if (e.button === 1 || (e.button === 0 && (tool === 'pan' || spaceHeld))) {
      e.preventDefault();
      drag = { kind: 'pan', start: local, x0: view.x0, y0: view.y0 };
      svg.setPointerCapture(e.pointerId);
      svg.classList.add('panning');
      return;
    }
    if (e.button !== 0) return;
    e.preventDefault();
    const list = ctx.clusters();
    const sel = ctx.selected();
    const handle = e.target.closest?.('[data-handle]');
    if (handle && !draft) {
      const kind = handle.dataset.handle;
      if (kind === 'ws') drag = { kind: 'workspace' };
      else if (kind === 'center') drag = { kind: 'move', i: sel, start: p, orig: JSON.parse(JSON.stringify(list[sel].spatial)) };
      else if (kind === 'axis1' || kind === 'axis2') drag = { kind, i: sel };
      else if (kind === 'vertex') drag = { kind: 'vertex', i: sel, vi: Number(handle.dataset.vi), orig: list[sel].spatial.vertices.map((v) => [...v]) };
      else if (kind === 'area-vertex') {
        const w = ctx.model.def.workspace;
        drag = { kind, vi: Number(handle.dataset.vi), orig: w.boundary.map((v) => [...v]), ws: [w.width, w.height] };
      }
      svg.setPointerCapture(e.pointerId);
      return;
    }
    const editable = ctx.clustersEditable();
    if (tool === 'select') {
      const i = clusterIndexAt(e.target);
      if (i !== null) {
        ctx.select(i);
        const sp = list[i].spatial;
        if (sp.type === 'gaussian' || sp.type === 'uniform_polygon') drag = { kind: 'move', i, start: p, orig: JSON.parse(JSON.stringify(sp)) };
      } else if (e.target.closest?.('[data-role="agent"]')) {
        const ai = Number(e.target.closest('[data-role="agent"]').dataset.aircraft) || 0;
        ctx.selectAircraft?.(ai);
        drag = { kind: 'agent', i: ai, offset: [agentStart(ai)[0] - p[0], agentStart(ai)[1] - p[1]] };
      } else if (e.target.closest?.('[data-role="search-area"]')) {
        if (sel !== null) ctx.select(null);
        areaSelected = true;
      } else {
        if (sel !== null) ctx.select(null);
        areaSelected = false;
        drag = { kind: 'pan', start: local, x0: view.x0, y0: view.y0 };
        svg.classList.add('panning');
      }
      render();
    } else if (tool === 'workspace') {
      drag = { kind: 'workspace' };
      onDragMove(p, local);
    } else if (tool === 'gaussian') {
      if (!editable) return message('This mission draws its clusters per run: there are no clusters to edit.');
      const mean = snapped(p);
      list.push(newGaussian(freshName(list), mean, 50, 50, 0));
      const i = list.length - 1;
      ctx.select(i);
      ctx.changed('add', i);
      drag = { kind: 'create', i, start: local };
      render();
    } else if (tool === 'polygon' || tool === 'area') {
      if (tool === 'polygon' && !editable) return message('This mission draws its clusters per run: there are no clusters to edit.');
      placed = { pointerId: e.pointerId, draft: draft ? draft.length : null };
      clickVertex(tool, local, p, count);
      render();
      return;
    } else if (tool === 'agent') {
      drag = { kind: 'agent', i: Math.min(ctx.activeAircraft?.() ?? 0, aircraftCount(ctx.model) - 1), offset: [0, 0] };
      onDragMove(p, local);
    }
    if (drag) svg.setPointerCapture(e.pointerId);
  }

  function onDragMove(p, local) {
    const list = ctx.clusters();
    const q = snapped(p);
    switch (drag.kind) {
      case 'pan':
        view.x0 = drag.x0 - (local[0] - drag.start[0]) / view.k;
        view.y0 = drag.y0 + (local[1] - drag.start[1]) / view.k;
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
        w.boundary[drag.vi] = nonNegative(q);
        growTo(w.boundary);
        ctx.changed('workspace');
        break;
      }
      case 'agent': {
        const a = aircraftParams(ctx.model, drag.i);
        a.start = snapped([p[0] + drag.offset[0], p[1] + drag.offset[1]]);
        ctx.changed('agent', drag.i);
        break;
      }
      case 'move': {
        const c = list[drag.i];
        const dx = snap(p[0] - drag.start[0], kGround());
        const dy = snap(p[1] - drag.start[1], kGround());
        if (c.spatial.type === 'gaussian') c.spatial.mean = [drag.orig.mean[0] + dx, drag.orig.mean[1] + dy];
        else c.spatial.vertices = drag.orig.vertices.map(([x, y]) => [x + dx, y + dy]);
        ctx.changed('geometry', drag.i);
        break;
      }
      case 'create':
      case 'axis1':
      case 'axis2': {
        const c = list[drag.i];
        if (drag.kind === 'create' && Math.hypot(local[0] - drag.start[0], local[1] - drag.start[1]) < 4) return;
        const m = c.spatial.mean;
        const v = [p[0] - m[0], p[1] - m[1]];
        const len = Math.round((Math.hypot(v[0], v[1]) / 2) * 10) / 10;
        const dir = Math.atan2(v[1], v[0]);
        if (drag.kind === 'create') setAxes(c, { s1: len, s2: len / 2, angle: dir });
        else if (drag.kind === 'axis1') setAxes(c, { ...c.axes, s1: len, angle: dir });
        else setAxes(c, { ...c.axes, s2: len, angle: dir - Math.PI / 2 });
        ctx.changed('geometry', drag.i);
        break;
      }
      case 'vertex': {
        const c = list[drag.i];
        c.spatial.vertices[drag.vi] = q;
        ctx.changed('geometry', drag.i);
        break;
      }
      default:
    }
    render();
  }

  function onPointerMove(e) {
    const local = localOf(e);
    const p = fromPx(local);
    hover = p;
    readout.hidden = false;
    const pr = proj();
    const kg = kGround();
    const g = pr.frame ? pr.toLatLon(toWorld(view, local)) : null;
    readout.textContent = `x ${p[0].toFixed(kg > 5 ? 1 : 0)} m, y ${p[1].toFixed(kg > 5 ? 1 : 0)} m${g ? ` \u00b7 ${formatLatLon(g)}` : ''}`;
    if (g) {
      readout.dataset.lat = String(g.lat);
      readout.dataset.lon = String(g.lon);
    }
    if (drag) onDragMove(p, local);
    else if (draft) render();
  }

  function onPointerUp(e) {
    if (!drag) return;
    const d = drag;
    drag = null;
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
    if (tool === draftFor && draft && draft.length >= 3) closeDraft();
  }

  function removeSelected() {
    const sel = ctx.selected();
    const list = ctx.clusters();
    if (sel === null || !list[sel]) return;
    list.splice(sel, 1);
    ctx.select(null);
    ctx.changed('remove', sel);
    render();
  }

  function nudge(dx, dy) {
    const sel = ctx.selected();
    const c = ctx.clusters()[sel];
    if (!c) return false;
    const sp = c.spatial;
    if (sp.type === 'gaussian') sp.mean = [sp.mean[0] + dx, sp.mean[1] + dy];
    else if (sp.type === 'uniform_polygon') sp.vertices = sp.vertices.map(([x, y]) => [x + dx, y + dy]);
    else return false;
    ctx.changed('geometry', sel);
    render();
    return true;
  }

  function onKeyDown(e) {
    if (isEditable(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
    if (document.querySelector('dialog[open]')) return;
    const k = e.key;
    if (k === ' ' && (pointerInside || e.target === svg)) {
      e.preventDefault();
      spaceHeld = true;
      svg.classList.add('space');
      return;
    }
    if (draft) {
      if (k === 'Enter') { e.preventDefault(); closeDraft(); return; }
      if (k === 'Escape') { draft = null; render(); return; }
      if (k === 'Backspace' || k === 'Delete') {
        e.preventDefault();
        draft.pop();
        if (!draft.length) draft = null;
        render();
        return;
      }
    }
    if (k === 'Delete' || k === 'Backspace') {
      if (ctx.selected() !== null) { e.preventDefault(); removeSelected(); }
      else if (areaSelected) { e.preventDefault(); clearArea(); }
      return;
    }
    if (k === 'Escape') {
      if (ctx.selected() !== null) { ctx.select(null); render(); }
      else if (areaSelected) { areaSelected = false; render(); }
      return;
    }
    if (k.startsWith('Arrow') && ctx.selected() !== null && e.target === svg) {
      const step = e.shiftKey ? 10 : 1;
      const d = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] }[k];
      if (nudge(...d)) e.preventDefault();
      return;
    }
    if (k === 'f' || k === 'F') { fit(); return; }
    if (k === '+' || k === '=') { zoomCentre(1.25); return; }
    if (k === '-') { zoomCentre(0.8); return; }
    const t = TOOLS.find((x) => x.key === k.toLowerCase());
    if (t && !e.shiftKey) setTool(t.id);
  }

  function onKeyUp(e) {
    if (e.key === ' ') {
      spaceHeld = false;
      svg.classList.remove('space');
    }
  }

  // Touch: one finger is the mouse's left button (tap to place, drag handles, drag empty
  // ground to pan with the select tool); a second finger turns the gesture into a pinch that
  // zooms about the fingers' midpoint and pans with it. These listeners come first and stop
  // the others while two fingers are down.
  const touches = new Map(); // pointerId -> local [x, y]
  let placed = null; // the last polygon vertex tap: {pointerId, draft (its length before, or null)}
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
    if (drag?.kind === 'create') {
      ctx.clusters().splice(drag.i, 1);
      ctx.select(null);
      ctx.changed('remove', drag.i);
    }
    if (placed && touches.has(placed.pointerId)) {
      if (placed.draft === null) draft = null;
      else if (draft) draft.length = placed.draft;
    }
    placed = null;
    drag = null;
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

  svg.setAttribute('tabindex', '0');
  svg.addEventListener('pointerdown', onPointerDown);
  svg.addEventListener('pointermove', onPointerMove);
  svg.addEventListener('pointerup', onPointerUp);
  svg.addEventListener('pointercancel', onPointerUp);
  svg.addEventListener('wheel', onWheel, { passive: false });
  svg.addEventListener('dblclick', onDblClick);
  svg.addEventListener('contextmenu', (e) => e.preventDefault());
  svg.addEventListener('pointerenter', () => { pointerInside = true; });
  svg.addEventListener('pointerleave', () => { pointerInside = false; hover = null; readout.hidden = true; if (draft) render(); });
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
    tool: () => tool,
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
      tiles?.set.destroy();
      observer.disconnect();
      clearTimeout(toastTimer);
      window.removeEventListener('keydown', onKeyDown);
      window.removeEventListener('keyup', onKeyUp);
    },
  };
}

function mixtureCentre(sp) {
  const pts = [];
  for (const comp of sp.components ?? []) {
    const c = comp.spatial;
    if (c?.type === 'gaussian') pts.push(c.mean);
    else if (c?.type === 'uniform_polygon') pts.push(...c.vertices);
  }
  if (!pts.length) return [0, 0];
  return [pts.reduce((t, p) => t + p[0], 0) / pts.length, pts.reduce((t, p) => t + p[1], 0) / pts.length];
}

