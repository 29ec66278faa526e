// The deck.gl layers of the mission view. Every mark of one kind goes into one layer,
// whatever its group: all fills (prior areas, track ellipses) in one polygon layer, all
// lines (prior outlines, candidates, the chosen plan, trail, sensor rings, ellipse outlines,
// the hovered track's history, the truth crosses) in one segment layer (segment_layer.js), all dots (agent,
// waypoints, detections, track means) in one scatterplot layer, the track labels in one
// text layer (the cluster names in another, not pickable) and the particles in their own
// layer (particle_layer.js). A team's aircraft (each with its trail, rings, plan, marker and
// name) are more items of the same segment, scatterplot and text layers. Fewer layers and fewer instances make a frame cheaper, which
// matters most on a software GPU (headless Chromium with SwiftShader). Hidden groups are
// left out of the data. Everything is collected in the mission's local metres and taken to
// the map's plane (scene.projection, src/geo/projection.js: Web Mercator for a mission with
// an origin and a basemap) in one place, toPlane(), before the layers are made.
import { ScatterplotLayer, SolidPolygonLayer, TextLayer } from '@deck.gl/layers';
import { COLORS, labelColor, ramp } from './colors.js';
import { circle, covEllipse } from './geometry.js';
import { ParticleLayer } from './particle_layer.js';
import { SegmentLayer, segmentData } from './segment_layer.js';

const FONT = 'system-ui, "Segoe UI", Roboto, "DejaVu Sans", Arial, sans-serif';
// the glyphs the text layer needs: printable ASCII
const CHARSET = (() => {
  const s = [];
  for (let c = 32; c < 127; ++c) s.push(String.fromCharCode(c));
  return s;
})();
const NONE = [0, 0, 0, 0];
const BG_PADDING = [3, 1];
const EMPTY = [];

// The prior's shapes: Gaussian clusters as 2-sigma ellipses, uniform polygons as their
// outline, grids as their bounding box; mixtures by component.
export function priorShapes(clusters) {
  const shapes = [];
  const walk = (spatial, name, cluster) => {
    if (!spatial) return;
    if (spatial.type === 'gaussian') shapes.push({ name, cluster, ring: covEllipse(spatial.mean, spatial.cov, 2), at: spatial.mean });
    else if (spatial.type === 'uniform_polygon') {
      const v = spatial.vertices;
      const at = [v.reduce((s, p) => s + p[0], 0) / v.length, v.reduce((s, p) => s + p[1], 0) / v.length];
      shapes.push({ name, cluster, ring: [...v, v[0]], at });
    } else if (spatial.type === 'grid') {
      const [ox, oy] = spatial.origin ?? [0, 0];
      const c = spatial.cell ?? 10;
      const w = (spatial.weights?.[0]?.length ?? 0) * c;
      const h = (spatial.weights?.length ?? 0) * c;
      shapes.push({ name, cluster, ring: [[ox, oy], [ox + w, oy], [ox + w, oy + h], [ox, oy + h], [ox, oy]], at: [ox + w / 2, oy + h / 2] });
    } else if (spatial.type === 'mixture') {
      for (const comp of spatial.components ?? []) walk(comp.spatial, name, cluster);
    }
  };
  (clusters ?? []).forEach((c, i) => walk(c.spatial, c.name ?? `cluster${i}`, i));
  return shapes;
}

// The fill of an area with POA p: the prior's colour, alpha from 10 (p = 0) to 120 (p = 1).
export function poaFill(p) {
  const [r, g, b] = COLORS.poa;
  return [r, g, b, Math.round(10 + 110 * Math.min(1, Math.max(0, p)))];
}

const fixed = (r) => (Number.isFinite(r) ? r.toFixed(2) : '?');
export const trackText = (e) => `${e.label} r=${fixed(e.r)}`;

// The tracks of a tick with their ellipses, colours and label stacking: each label
// (highest r first) moves up until its box overlaps no label placed before it, at the zoom
// pxPerM (pixels per metre).
export function trackData(estimates, pxPerM = 1) {
  const data = (estimates ?? []).map((e) => ({ ...e, ring: covEllipse(e.mean, e.cov, 2, 36), color: labelColor(e.label), stack: 0 }));
  const boxes = [];
  for (const d of [...data].sort((a, b) => b.r - a.r || (a.label < b.label ? -1 : 1))) {
    const sx = d.mean[0] * pxPerM;
    const sy = -d.mean[1] * pxPerM;
    const hw = trackText(d).length * 3.6 + 4;
    const clash = (cy) => boxes.some((b) => Math.abs(b.x - sx) < b.hw + hw && Math.abs(b.y - cy) < 16);
    let k = 0;
    while (k < 12 && clash(sy - 16 - 17 * k)) ++k;
    d.stack = k;
    boxes.push({ x: sx, y: sy - 16 - 17 * k, hw });
  }
  return data;
}

// A long path (a trail of thousands of ticks) cut to at most `max` points, keeping the last.
export function thin(path, max = 600) {
  if (path.length <= max) return path;
  const step = Math.ceil(path.length / max);
  const out = [];
  for (let i = 0; i < path.length; i += step) out.push(path[i]);
  if (out[out.length - 1] !== path[path.length - 1]) out.push(path[path.length - 1]);
  return out;
}

// The candidates' value range and the chosen one.
function planParts(plan) {
  const cands = plan?.candidates ?? [];
  let lo = Infinity;
  let hi = -Infinity;
  for (const c of cands) {
    if (Number.isFinite(c.value)) {
      lo = Math.min(lo, c.value);
      hi = Math.max(hi, c.value);
    }
  }
  const best = cands.find((c) => c.action === plan?.best) ?? null;
  const p0 = best?.path?.[0];
  const stays = Boolean(p0 && best.path.every((p) => p[0] === p0[0] && p[1] === p0[1]));
  return { cands, best, stays, range: cands.length ? [lo, hi] : null, norm: (v) => (hi > lo ? (v - lo) / (hi - lo) : 1) };
}

// A team's aircraft as drawn: each with its own colour, trail, sensor rings, plan and name;
// the candidates of all of them coloured on one value range.
function teamParts(team) {
  const parts = team.map((a) => ({ ...a, trail: thin(a.trail ?? []), waypoints: a.plan?.waypoints ?? [], plan: planParts(a.plan) }));
  let lo = Infinity;
  let hi = -Infinity;
  for (const a of parts) {
    if (!a.plan.range) continue;
    lo = Math.min(lo, a.plan.range[0]);
    hi = Math.max(hi, a.plan.range[1]);
  }
  const range = hi >= lo ? [lo, hi] : null;
  return { parts, range, norm: (v) => (hi > lo ? (v - lo) / (hi - lo) : 1) };
}

// The marks' positions from local metres into the map's plane: polygons and paths by their
// (densified) points, dots and labels by their anchor. Without a projection (or the metric
// plane) they are left as they are.
function toPlane(projection, { fills, paths, points, texts, names }) {
  if (!projection?.mercator) return;
  for (const f of fills) f.polygon = projection.path(f.polygon);
  for (const p of paths) p.path = projection.path(p.path);
  for (const d of [...points, ...texts, ...names]) d.at = projection.forward(d.at);
}

// scene: {shapes, tick, agent, trail, sensor, tracks (trackData), particles (binary data,
// already in the plane), hovered, historyPath, visible: {prior, particles, plan, agent, tracks,
// detections, truth}, showTruth, pxPerM (screen pixels per ground metre), projection, team?} ->
// {layers, range, counts}. team (a team of more than one, in its order): [{name, color
// [r, g, b], at [x, y] | null, trail, sensor {r_in, r_out}, plan | null}], in local metres
// like the rest (toPlane() projects its marks too); with it, each aircraft is drawn in its
// colour in place of the one agent (agent, trail, sensor and tick.plan are then not used).
export function sceneLayers(scene) {
  const { shapes, tick, agent, sensor, tracks, particles, hovered, visible } = scene;
  const team = scene.team?.length ? teamParts(scene.team) : null;
  const trail = team ? [] : thin(scene.trail);
  const historyPath = thin(scene.historyPath ?? []);
  const fills = [];
  const paths = [];
  const points = [];
  const texts = [];
  const names = [];
  const plan = planParts(team ? null : tick?.plan);
  const at = !team && agent ? [agent.x, agent.y] : null;

  if (visible.prior) {
    // Each area shaded by its POA now (the tick's search readout): the darker, the likelier
    // an unfound object is there; without a readout the plain prior fill.
    const areas = tick?.areas ?? [];
    for (const s of shapes) {
      const poa = areas[s.cluster]?.poa;
      const color = Number.isFinite(poa) ? poaFill(poa) : COLORS.priorFill;
      fills.push({ polygon: s.ring, color, area: s.cluster });
      paths.push({ path: s.ring, color: COLORS.prior, width: 1.5 });
      names.push({ at: s.at, text: Number.isFinite(poa) ? `${s.name} POA ${(100 * poa).toFixed(0)}%` : s.name });
    }
  }
  if (visible.tracks) {
    for (const d of tracks) {
      const hot = d.label === hovered;
      fills.push({ polygon: d.ring, color: [...d.color, hot ? 60 : d.kind === 'gm' ? 34 : 18], track: d });
    }
  }
  if (visible.plan) {
    for (const c of plan.cands) if (c !== plan.best) paths.push({ path: c.path, color: [...ramp(plan.norm(c.value)), 220], width: 2 });
    for (const a of team?.parts ?? []) for (const c of a.plan.cands) if (c !== a.plan.best) paths.push({ path: c.path, color: [...ramp(team.norm(c.value)), 220], width: 2 });
  }
  if (visible.agent) {
    if (trail.length > 1) paths.push({ path: trail, color: COLORS.trail, width: 2 });
    if (at) {
      paths.push({ path: circle(at, sensor.r_out, 48), color: COLORS.ringOut, width: 1.5 });
      paths.push({ path: circle(at, sensor.r_in, 48), color: COLORS.ringIn, width: 1.5 });
    }
    for (const a of team?.parts ?? []) {
      if (a.trail.length > 1) paths.push({ path: a.trail, color: [...a.color, 150], width: 2 });
      if (a.at) {
        paths.push({ path: circle(a.at, a.sensor.r_out, 48), color: [...a.color, 80], width: 1.5 });
        paths.push({ path: circle(a.at, a.sensor.r_in, 48), color: [...a.color, 160], width: 1.5 });
      }
    }
  }
  if (visible.tracks) {
    for (const d of tracks) {
      const hot = d.label === hovered;
      paths.push({ path: d.ring, color: [...d.color, d.kind === 'gm' ? 255 : 200], width: hot ? 3.5 : d.kind === 'gm' ? 2.5 : 1.2 });
    }
  }
  if (hovered && historyPath?.length > 1) paths.push({ path: historyPath, color: [...labelColor(hovered), 230], width: 3 });
  if (visible.plan && plan.best) {
    if (!plan.stays) paths.push({ path: plan.best.path, color: COLORS.best, width: 5 });
    else points.push({ at: plan.best.path[0], radius: 12, fill: NONE, line: COLORS.best, lineWidth: 3 });
    for (const w of tick.plan.waypoints ?? []) points.push({ at: w, radius: 2.5, fill: [255, 255, 255, 255], line: COLORS.waypoint, lineWidth: 1.5 });
  }
  if (visible.plan) {
    // each aircraft's chosen plan in its colour, over a white casing
    for (const a of team?.parts ?? []) {
      const best = a.plan.best;
      if (!best) continue;
      const color = [...a.color, 255];
      if (!a.plan.stays) {
        paths.push({ path: best.path, color: [255, 255, 255, 230], width: 7 });
        paths.push({ path: best.path, color, width: 4.5 });
      } else points.push({ at: best.path[0], radius: 12, fill: NONE, line: color, lineWidth: 3 });
      for (const w of a.waypoints) points.push({ at: w, radius: 2.5, fill: [255, 255, 255, 255], line: color, lineWidth: 1.5 });
    }
  }
  if (visible.detections) for (const z of tick?.detections ?? []) points.push({ at: z, radius: 3.5, fill: COLORS.detection, line: COLORS.detectionLine, lineWidth: 1 });
  if (scene.showTruth) {
    // a dark cross over a white one, 6 px from the centre at the current zoom
    const r = 6 / Math.max(1e-9, scene.pxPerM ?? 1);
    for (const [color, width] of [[[255, 255, 255, 230], 5], [COLORS.truth, 2.5]]) {
      for (const o of tick?.truth ?? []) {
        paths.push({ path: [[o.x - r, o.y - r], [o.x + r, o.y + r]], color, width });
        paths.push({ path: [[o.x - r, o.y + r], [o.x + r, o.y - r]], color, width });
      }
    }
  }
  if (visible.agent && at) points.push({ at, radius: 7, fill: COLORS.agent, line: [255, 255, 255, 255], lineWidth: 2 });
  if (visible.agent) {
    for (const a of team?.parts ?? []) {
      if (!a.at) continue;
      points.push({ at: a.at, radius: 7, fill: [...a.color, 255], line: [255, 255, 255, 255], lineWidth: 2 });
      texts.push({ at: a.at, text: a.name, color: [...a.color, 255], size: 12, offset: [0, -18], bg: [255, 255, 255, 215] });
    }
  }
  if (visible.tracks) {
    for (const d of tracks) {
      points.push({ at: d.mean, radius: d.kind === 'gm' ? 4.5 : 4, fill: d.kind === 'gm' ? [...d.color, 255] : [255, 255, 255, 230], line: [...d.color, 255], lineWidth: 2, track: d });
      texts.push({ at: d.mean, text: trackText(d), color: [...d.color, 255], size: 12, offset: [0, -16 - 17 * d.stack], bg: d.label === hovered ? [255, 245, 200, 245] : [255, 255, 255, 215], track: d });
    }
  }

  toPlane(scene.projection, { fills, paths, points, texts, names });

  const layers = [
    new SolidPolygonLayer({
      id: 'fills',
      data: fills,
      getPolygon: (d) => d.polygon,
      getFillColor: (d) => d.color,
      pickable: true,
    }),
    new TextLayer({
      id: 'prior-names',
      data: names,
      getPosition: (d) => d.at,
      getText: (d) => d.text,
      getColor: [90, 100, 120, 120],
      getSize: 12,
      characterSet: CHARSET,
      fontFamily: FONT,
      fontWeight: 600,
    }),
    new ParticleLayer({
      id: 'particles',
      data: visible.particles ? particles : EMPTY,
      radius: 1.6,
    }),
    new SegmentLayer({
      id: 'paths',
      data: segmentData(paths),
    }),
    new ScatterplotLayer({
      id: 'points',
      data: points,
      getPosition: (d) => d.at,
      getRadius: (d) => d.radius,
      radiusUnits: 'pixels',
      filled: true,
      stroked: true,
      getFillColor: (d) => d.fill,
      getLineColor: (d) => d.line,
      getLineWidth: (d) => d.lineWidth,
      lineWidthUnits: 'pixels',
      pickable: true,
    }),
    new TextLayer({
      id: 'text',
      data: texts,
      getPosition: (d) => d.at,
      getText: (d) => d.text,
      getColor: (d) => d.color,
      getSize: (d) => d.size,
      getPixelOffset: (d) => d.offset,
      characterSet: CHARSET,
      fontFamily: FONT,
      fontWeight: 600,
      background: true,
      getBackgroundColor: (d) => d.bg,
      backgroundPadding: BG_PADDING,
      pickable: true,
    }),
  ];
  return {
    layers,
    range: visible.plan ? (team ? team.range : plan.range) : null,
    counts: {
      particles: visible.particles ? particles.length : 0,
      particleLabels: visible.particles ? particles.labels : 0,
      tracks: visible.tracks ? tracks.length : 0,
      candidates: visible.plan ? (team ? team.parts.reduce((n, a) => n + a.plan.cands.length, 0) : plan.cands.length) : 0,
      truth: scene.showTruth ? (tick?.truth?.length ?? 0) : 0,
      trail: visible.agent ? (team ? (scene.team[0].trail?.length ?? 0) : scene.trail.length) : 0,
      agents: visible.agent ? (team ? team.parts.filter((a) => a.at).length : at ? 1 : 0) : 0,
    },
  };
}
