// The editor map's drawing (map_editor.js renders them in order): the grid of the local metres
// (projected on the Mercator plane), the scale bar, the workspace and its search area, the
// clusters and the selected one's handles, each aircraft's start, the polygon being clicked.
// Every layer is an SVG group drawn through the plane (map_plane.js) from the model and the
// editor's state.
import { s } from './svg.js';
import { toLocal, toWorld } from './view.js';
import { axesFromCov, boxOf, describeArea, formatMetres, niceStep } from './geometry.js';
import { aircraftColor, aircraftCount, aircraftName, aircraftSensor } from './team.js';
import { circle, covEllipse } from '../view/geometry.js';
import { formatLatLon } from '../geo/lat_lon.js';
import { nonNegative } from './map_plane.js';

const HANDLE_R = 6;

export function createLayers(ed) {
  const { ctx, view, st, ws, agentStart, boundary } = ed;
  const { proj, toPx, fromPx, pathD, kGround } = ed.plane;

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
    if (st.tool === 'select' || st.tool === 'workspace') {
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
    return s('g', { class: `search-area${st.areaSelected ? ' selected' : ''}`, dataset: { role: 'search-area' } },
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
    const g = s('g', { class: `draft${st.draftFor === 'area' ? ' area' : ''}` });
    if (!st.draft) return g;
    const pts = st.draft.map((v) => toPx(v));
    const next = st.hover && (st.draftFor === 'area' ? nonNegative(st.hover) : st.hover);
    const all = next ? [...st.draft, next] : st.draft;
    if (all.length > 1) g.append(s('path', { d: pathD(all) }));
    pts.forEach(([x, y], i) => g.append(s('circle', { cx: x, cy: y, r: i === 0 ? 6 : 4, class: i === 0 ? 'first' : null })));
    return g;
  }

  return { gridLayer, scaleBar, workspaceLayer, areaLayer, areaHandles, clusterShape, handlesOf, agentLayer, draftLayer };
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
