// Areas from the files operators already have: a GeoJSON, KML or GPX file (CalTopo, Google
// Earth, ATAK and QGIS export these), read in the browser (KML and GPX through
// @tmcw/togeojson, GeoJSON as RFC 7946), planned into the mission's local metres about its
// origin (src/geo/enu.js, the server's formulas). readGeoFile() throws an Error naming the
// file and what is wrong; planImport() throws too, and only applyImport() changes the model,
// so a bad file creates nothing.
//
// What becomes what: a Polygon (or each polygon of a MultiPolygon) and a
// closed LineString (a GPX track or route that ends where it starts, within 1 m) are areas: the
// first the search area and the rest uniform-polygon clusters (polygons = 'area'), or all of
// them uniform-polygon clusters (polygons = 'clusters'); a Point (a GPX waypoint, a KML
// placemark) is a Gaussian cluster's mean (50 m 1-sigma). Open lines are left out (counted).
// A polygon's holes (inner rings) cannot be kept, the mission format has none: its outer ring
// is used and the holes are counted (plan.holes, per area in plan.holesIn) so that the screen
// says so, naming the file.
// The origin: the mission's when it has one (every position must then lie north and east of
// it, as the workspace is anchored there); otherwise the south-west corner of the file's
// bounding box in its tangent plane, so every position has x, y >= 0. The workspace grows to
// contain everything.
import { gpx, kml } from '@tmcw/togeojson';
import { enuFrame } from '../geo/enu.js';
import { freshName, newGaussian, newPolygon } from './model.js';
import { polygonArea, polygonProblem } from './geometry.js';
import { aircraftCount, aircraftParams } from './team.js';

const MAX_RANGE_M = 100000; // the server's limit for a search area about its origin
const MAX_VERTICES = 10000;
const POINT_SIGMA_M = 50;

function fail(name, why) {
  throw new Error(`${name}: ${why}`);
}

function parseXml(name, text) {
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const err = doc.getElementsByTagName('parsererror')[0];
  if (err) fail(name, `not well-formed XML (${(err.textContent || '').trim().split('\n')[0].slice(0, 160)})`);
  return doc;
}

// The file as a GeoJSON FeatureCollection.
export async function readGeoFile(file) {
  const name = file.name || 'the file';
  const text = await file.text();
  const ext = (name.match(/\.([^.]+)$/)?.[1] ?? '').toLowerCase();
  if (ext === 'kml') {
    const doc = parseXml(name, text);
    if (!doc.getElementsByTagName('kml').length && doc.documentElement.localName !== 'kml') fail(name, 'not a KML file (no <kml> element)');
    return kml(doc);
  }
  if (ext === 'gpx') {
    const doc = parseXml(name, text);
    if (doc.documentElement.localName !== 'gpx') fail(name, 'not a GPX file (no <gpx> element)');
    return gpx(doc);
  }
  if (ext === 'geojson' || ext === 'json') {
    let j;
    try {
      j = JSON.parse(text);
    } catch (e) {
      fail(name, `not valid JSON (${e.message})`);
    }
    if (j?.type === 'FeatureCollection' && Array.isArray(j.features)) return j;
    if (j?.type === 'Feature') return { type: 'FeatureCollection', features: [j] };
    if (typeof j?.type === 'string' && 'coordinates' in j) return { type: 'FeatureCollection', features: [{ type: 'Feature', geometry: j, properties: {} }] };
    fail(name, 'not GeoJSON: expected a FeatureCollection, a Feature or a geometry');
  }
  fail(name, 'not a GeoJSON, KML or GPX file (the name must end in .geojson, .json, .kml or .gpx)');
  return null;
}

function position(name, where, p) {
  if (!Array.isArray(p) || p.length < 2 || !p.slice(0, 2).every(Number.isFinite)) fail(name, `${where}: a position is not [lon, lat]`);
  const [lon, lat] = p;
  if (lon < -180 || lon > 180 || lat < -90 || lat > 90) fail(name, `${where}: [${lon}, ${lat}] is not a longitude in -180..180 and a latitude in -90..90`);
  return [lon, lat];
}

// Areas (open rings of [lon, lat]), points and the count of open lines, with names.
function collect(name, fc) {
  const areas = [], points = [];
  let lines = 0;
  const visit = (g, props, where) => {
    if (!g) return;
    const label = typeof props?.name === 'string' ? props.name.trim().slice(0, 64) : '';
    switch (g.type) {
      case 'Point':
        points.push({ name: label, at: position(name, where, g.coordinates) });
        break;
      case 'MultiPoint':
        for (const p of g.coordinates ?? []) points.push({ name: label, at: position(name, where, p) });
        break;
      case 'Polygon': {
        const ring = (g.coordinates?.[0] ?? []).map((p) => position(name, where, p));
        if (ring.length < 4) fail(name, `${where}: a polygon needs at least 3 distinct vertices`);
        areas.push({ name: label, ring: ring.slice(0, -1), holes: Math.max(0, (g.coordinates?.length ?? 1) - 1) });
        break;
      }
      case 'MultiPolygon':
        for (const poly of g.coordinates ?? []) visit({ type: 'Polygon', coordinates: poly }, props, where);
        break;
      case 'LineString': {
        const line = (g.coordinates ?? []).map((p) => position(name, where, p));
        const closed = line.length >= 4 && Math.abs(line[0][0] - line.at(-1)[0]) < 1e-5 && Math.abs(line[0][1] - line.at(-1)[1]) < 1e-5;
        if (closed) areas.push({ name: label, ring: line.slice(0, -1), holes: 0 });
        else lines += 1;
        break;
      }
      case 'MultiLineString':
        for (const l of g.coordinates ?? []) visit({ type: 'LineString', coordinates: l }, props, where);
        break;
      case 'GeometryCollection':
        for (const x of g.geometries ?? []) visit(x, props, where);
        break;
      default:
        fail(name, `${where}: unknown geometry type '${g.type}'`);
    }
  };
  (fc.features ?? []).forEach((f, i) => visit(f?.geometry, f?.properties, `feature ${i + 1}${f?.properties?.name ? ` (${f.properties.name})` : ''}`));
  return { areas, points, lines };
}

// What the file adds, in local metres; throws (naming the file) when it cannot be used.
// model: the editor's model (read only here); polygons: 'area' | 'clusters'.
export function planImport(name, fc, model, polygons) {
  const { areas, points, lines } = collect(name, fc);
  if (!areas.length && !points.length) fail(name, `holds no polygon, closed track or point${lines ? ` (${lines} open line${lines === 1 ? '' : 's'}, which cannot be an area)` : ''}`);
  const all = [...areas.flatMap((a) => a.ring), ...points.map((p) => p.at)];
  let origin = model.def.origin ?? null;
  const given = !!origin;
  // points alone: a margin of 3 sigma about them, so that their clusters lie in the workspace
  const pad = !given && !areas.length ? 3 * POINT_SIGMA_M : 0;
  if (!given) {
    // the south-west corner of the bounding box in its own tangent plane
    const lat0 = Math.min(...all.map((p) => p[1]));
    const lon0 = Math.min(...all.map((p) => p[0]));
    const f0 = enuFrame({ lat: lat0, lon: lon0, alt: 0 });
    const xy = all.map(([lon, lat]) => f0.toPlane(lat, lon));
    const corner = f0.fromPlane([Math.min(...xy.map((p) => p[0])) - pad, Math.min(...xy.map((p) => p[1])) - pad]);
    origin = { lat: corner.lat, lon: corner.lon, alt: 0 };
  }
  const frame = enuFrame(origin);
  const local = ([lon, lat], where) => {
    const [x, y] = frame.toPlane(lat, lon);
    if (!Number.isFinite(x) || Math.hypot(x, y) > MAX_RANGE_M) fail(name, `${where} is more than ${MAX_RANGE_M / 1000} km from the mission's origin`);
    // the corner origin gives exactly 0 up to rounding; a given one must have everything north-east of it
    if (x < -1e-3 || y < -1e-3) fail(name, `${where} lies ${x < 0 ? 'west' : 'south'} of the mission's origin (${origin.lat.toFixed(6)}, ${origin.lon.toFixed(6)}): the workspace starts there`);
    return [Math.max(0, x), Math.max(0, y)];
  };
  const rings = areas.map((a, i) => {
    if (a.ring.length > MAX_VERTICES) fail(name, `area ${i + 1} has ${a.ring.length} vertices (at most ${MAX_VERTICES})`);
    let vs = a.ring.map((p) => local(p, `area ${i + 1}${a.name ? ` (${a.name})` : ''}`));
    if (polygonArea(vs) < 0) vs = vs.reverse();
    const problem = polygonProblem(vs);
    if (problem) fail(name, `area ${i + 1}${a.name ? ` (${a.name})` : ''}: ${problem}`);
    return { name: a.name, vertices: vs };
  });
  const means = points.map((p, i) => ({ name: p.name, mean: local(p.at, `point ${i + 1}${p.name ? ` (${p.name})` : ''}`) }));
  const searchArea = polygons === 'area' && rings.length ? rings[0] : null;
  const holesIn = areas.map((a, i) => ({ area: i + 1, name: a.name, holes: a.holes })).filter((a) => a.holes > 0);
  const holes = holesIn.reduce((n, a) => n + a.holes, 0);
  return { origin, originFromFile: !given, pad, searchArea, polygons: searchArea ? rings.slice(1) : rings, points: means, lines, holes, holesIn };
}

function inside([x, y], vs) {
  let c = false;
  for (let i = 0, j = vs.length - 1; i < vs.length; j = i++) {
    const [xi, yi] = vs[i], [xj, yj] = vs[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) c = !c;
  }
  return c;
}

// Where aircraft that must move go: the place given, or beside it (50 m steps east and west,
// then north and south) when another moved aircraft is already there, as long as the spot is
// inside (`ok`); else the place itself. Rounded to the millimetre.
function spread(place, taken, ok) {
  const round = (p) => [Math.round(p[0] * 1000) / 1000, Math.round(p[1] * 1000) / 1000];
  const free = (p) => !taken.some((q) => Math.hypot(q[0] - p[0], q[1] - p[1]) < 1);
  for (let k = 0; k <= 8; ++k) {
    const d = 50 * Math.ceil(k / 2) * (k % 2 ? 1 : -1);
    for (const p of k ? [[place[0] + d, place[1]], [place[0], place[1] + d]] : [place]) {
      const q = round(p);
      if (ok(q) && free(q)) return q;
    }
  }
  return round(place);
}

// Applies a plan to the model (the prior clusters, the search area, the origin, the
// workspace and, for each aircraft of the team (team.js; the one agent's is def.agent) whose
// start is outside the new search area (or, without one, the workspace), the start: the
// area's centroid (the workspace's centre), the aircraft moved side by side).
export function applyImport(plan, model) {
  const def = model.def;
  if (plan.originFromFile) def.origin = plan.origin;
  const ws = def.workspace ?? (def.workspace = {});
  const pts = [...(plan.searchArea?.vertices ?? []), ...plan.polygons.flatMap((p) => p.vertices), ...plan.points.map((p) => p.mean)];
  const xmax = Math.max(...pts.map((p) => p[0])), ymax = Math.max(...pts.map((p) => p[1]));
  ws.width = Math.ceil(Math.max(plan.originFromFile ? 1 : ws.width ?? 0, xmax + plan.pad) * 1000) / 1000;
  ws.height = Math.ceil(Math.max(plan.originFromFile ? 1 : ws.height ?? 0, ymax + plan.pad) * 1000) / 1000;
  const names = (c, stem) => (c.name && !model.prior.some((x) => x.name === c.name) ? c.name : freshName(model.prior, stem));
  for (const p of plan.polygons) model.prior.push(newPolygon(names(p, 'area'), p.vertices));
  for (const p of plan.points) model.prior.push(newGaussian(names(p, 'point'), p.mean, POINT_SIGMA_M, POINT_SIGMA_M, 0));
  let ok;
  let place;
  if (plan.searchArea) {
    const vs = plan.searchArea.vertices;
    ws.boundary = vs.map((v) => [...v]);
    ok = (p) => inside(p, vs);
    // the area's centroid when inside it, else the middle of its first edge, nudged inwards
    const a = polygonArea(vs);
    let cx = 0, cy = 0;
    for (let i = 0; i < vs.length; ++i) {
      const [x0, y0] = vs[i], [x1, y1] = vs[(i + 1) % vs.length];
      const k = x0 * y1 - x1 * y0;
      cx += (x0 + x1) * k;
      cy += (y0 + y1) * k;
    }
    place = [cx / (6 * a), cy / (6 * a)];
    if (!inside(place, vs)) place = [(vs[0][0] + vs[1][0] + vs[2][0]) / 3, (vs[0][1] + vs[1][1] + vs[2][1]) / 3];
  } else {
    ok = (p) => p[0] >= 0 && p[0] <= ws.width && p[1] >= 0 && p[1] <= ws.height;
    place = [ws.width / 2, ws.height / 2];
  }
  const taken = [];
  for (let i = 0; i < aircraftCount(model); ++i) {
    const a = aircraftParams(model, i);
    const st = a.start;
    if (st && Number.isFinite(st[0]) && Number.isFinite(st[1]) && ok(st)) continue;
    a.start = spread(place, taken, ok);
    taken.push(a.start);
  }
}

// The notice for a file whose polygons had holes, or null: "valley.kml: its 2 holes were not
// used (area 1 (valley floor): 2): the mission format has no holes, so the areas include them."
export function describeHoles(name, plan) {
  if (!plan.holes) return null;
  const where = plan.holesIn.map((a) => `area ${a.area}${a.name ? ` (${a.name})` : ''}: ${a.holes}`).join(', ');
  return `${name}: its ${plan.holes} hole${plan.holes === 1 ? ' was' : 's were'} not used (${where}): the mission format has no holes, so ` +
    'the search area and clusters cover them. Draw the area around them, or split it, if they must not be searched.';
}

// "2 areas (the search area and 1 uniform cluster), 3 points, origin set from the file"
export function describeImport(name, plan) {
  const parts = [];
  if (plan.searchArea) parts.push('the search area');
  if (plan.polygons.length) parts.push(`${plan.polygons.length} uniform-polygon cluster${plan.polygons.length === 1 ? '' : 's'}`);
  if (plan.points.length) parts.push(`${plan.points.length} Gaussian cluster${plan.points.length === 1 ? '' : 's'} at its points`);
  if (plan.lines) parts.push(`${plan.lines} open line${plan.lines === 1 ? '' : 's'} left out`);
  if (plan.holes) parts.push(`${plan.holes} hole${plan.holes === 1 ? '' : 's'} not used`);
  return `${name}: ${parts.join(', ')}${plan.originFromFile ? `; origin set from the file (${plan.origin.lat.toFixed(6)}, ${plan.origin.lon.toFixed(6)})` : ''}.`;
}
