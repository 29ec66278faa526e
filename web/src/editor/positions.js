// Positions typed as latitude and longitude in the mission editor. A mission with a geodetic
// origin shows its position fields (agent start, a Gaussian's mean, a polygon's vertices) as
// latitude and longitude unless the operator switched them to metres (model.positions =
// 'metres'); what is typed is taken to the mission's local metres by the server's formulas
// (src/geo/enu.js) and stored as metres, the API's unit, which are shown beside it. A value
// that is not a latitude or longitude, or a place the local frame cannot hold, is refused with
// an error beside the field that names it, and the model keeps its value.
import { el } from '../dom.js';
import { enuFrame } from '../geo/enu.js';

const MAX_RANGE = 1000e3; // m: farther from the origin than this, the tangent plane is no map

let cached = null;
export function frameOf(origin) {
  const key = `${origin.lat},${origin.lon},${origin.alt ?? 0}`;
  if (cached?.key !== key) cached = { key, frame: enuFrame(origin) };
  return cached.frame;
}

// Whether the model's positions are shown and typed as latitude and longitude.
export const latLonMode = (model) => Boolean(model.def.origin) && model.positions !== 'metres';

// A latitude or longitude as typed: decimal degrees, with an optional degree sign and N/S or
// E/W ("47.3769", "-8.5", "47.3769° N", "8.5417 E"). Returns {value} or {error}.
export function parseDegrees(text, kind) {
  const t = String(text).trim().replace(/\u00b0/g, ' ').replace(/\s+/g, ' ');
  const m = t.match(/^([+-]?(?:\d+(?:\.\d*)?|\.\d+))\s?([NSEWnsew])?$/);
  const range = kind === 'lat' ? 90 : 180;
  const what = kind === 'lat' ? 'latitude' : 'longitude';
  if (!m) return { error: `"${text}" is not a ${what} (decimal degrees${kind === 'lat' ? ', N positive' : ', E positive'})` };
  const h = m[2]?.toUpperCase();
  if (h && (kind === 'lat' ? !'NS'.includes(h) : !'EW'.includes(h))) return { error: `"${text}": a ${what} takes ${kind === 'lat' ? 'N or S' : 'E or W'}` };
  let v = Number(m[1]);
  if (h === 'S' || h === 'W') v = -Math.abs(v);
  if (!(Math.abs(v) <= range)) return { error: `${v} is not a ${what} (-${range} to ${range}\u00b0)` };
  return { value: v };
}

// A latitude and longitude -> local metres [x, y], or {error}.
export function toLocalMetres(origin, lat, lon) {
  const p = frameOf(origin).toPlane(lat, lon);
  if (!Number.isFinite(p[0]) || !Number.isFinite(p[1]) || Math.hypot(p[0], p[1]) > MAX_RANGE) {
    return { error: `${lat}, ${lon} is more than ${MAX_RANGE / 1000} km from the mission's origin` };
  }
  return { value: p };
}

export const fmtDeg = (v) => (Number.isFinite(v) ? String(+v.toFixed(7)) : '');
const fmtM = (v) => (Number.isFinite(v) ? `${+v.toFixed(2)}` : '?');

// A position field in latitude and longitude: two inputs (data-part lat and lon, inside an
// element carrying data-pointer=ptr so that the server's errors about ptr go beside it), the
// local metres shown below, and an error naming the field when a value is refused.
// opts: {label ("Start"), ptr ("/agent/start"), origin() -> {lat, lon, alt}, get() -> [x, y] |
// undefined, set([x, y])} -> {element, refresh()}
export function latLonField({ label, ptr, origin, get, set, testid }) {
  const input = (kind) => el('input', {
    type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', class: 'latlon-input',
    'aria-label': `${label} ${kind === 'lat' ? 'latitude' : 'longitude'} (\u00b0)`, dataset: { part: kind },
    placeholder: kind === 'lat' ? 'lat \u00b0N' : 'lon \u00b0E',
  });
  const lat = input('lat');
  const lon = input('lon');
  const metres = el('div', { class: 'muted latlon-metres', 'data-testid': testid ? `${testid}-metres` : null });
  const error = el('div', { class: 'field-error latlon-error', role: 'alert', hidden: true });
  const element = el('div', { class: 'latlon-field field-group', 'data-pointer': ptr, 'data-testid': testid ?? null },
    el('div', { class: 'latlon-row' }, el('label', {}, 'lat', lat), el('label', {}, 'lon', lon)), metres, error);

  function showMetres() {
    const p = get();
    metres.textContent = p ? `x ${fmtM(p[0])} m, y ${fmtM(p[1])} m` : '';
  }

  function refresh() {
    const o = origin();
    const p = o ? get() : null;
    const g = p ? frameOf(o).fromPlane(p) : null;
    if (document.activeElement !== lat) lat.value = g ? fmtDeg(g.lat) : '';
    if (document.activeElement !== lon) lon.value = g ? fmtDeg(g.lon) : '';
    if (document.activeElement !== lat && document.activeElement !== lon) error.hidden = true;
    showMetres();
  }

  function typed() {
    if (!origin()) return;
    const a = parseDegrees(lat.value, 'lat');
    const b = parseDegrees(lon.value, 'lon');
    const bad = a.error ? `${label} latitude: ${a.error}` : b.error ? `${label} longitude: ${b.error}` : null;
    let p = null;
    let err = bad;
    if (!err) {
      const q = toLocalMetres(origin(), a.value, b.value);
      if (q.error) err = `${label}: ${q.error}`;
      else p = q.value;
    }
    error.textContent = err ?? '';
    error.hidden = !err;
    lat.setAttribute('aria-invalid', String(Boolean(a.error || (err && !b.error))));
    lon.setAttribute('aria-invalid', String(Boolean(b.error)));
    if (p) {
      set(p);
      showMetres();
    }
  }
  lat.addEventListener('input', typed);
  lon.addEventListener('input', typed);
  for (const i of [lat, lon]) i.addEventListener('blur', () => { if (error.hidden) refresh(); });

  refresh();
  return { element, refresh };
}

// Vertices typed as "lat lon; lat lon; ..." -> {value: [[x, y], ...]} or {error}.
export function parseLatLonVertices(text, origin) {
  const parts = text.split(';').map((p) => p.trim()).filter(Boolean);
  const out = [];
  for (let i = 0; i < parts.length; ++i) {
    const ab = parts[i].split(/[\s,]+/).filter(Boolean);
    if (ab.length !== 2) return { error: `vertex ${i + 1} ("${parts[i]}") is not "lat lon"` };
    const a = parseDegrees(ab[0], 'lat');
    if (a.error) return { error: `vertex ${i + 1}: ${a.error}` };
    const b = parseDegrees(ab[1], 'lon');
    if (b.error) return { error: `vertex ${i + 1}: ${b.error}` };
    const q = toLocalMetres(origin, a.value, b.value);
    if (q.error) return { error: `vertex ${i + 1}: ${q.error}` };
    out.push(q.value);
  }
  return { value: out };
}

export const formatLatLonVertices = (vs, origin) => vs.map((v) => {
  const g = frameOf(origin).fromPlane(v);
  return `${fmtDeg(g.lat)} ${fmtDeg(g.lon)}`;
}).join('; ');
