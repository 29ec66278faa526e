// The mission's geodetic origin typed in the editor (the definition's "origin": {lat, lon, alt},
// docs/mission-format.md): latitude and longitude (decimal degrees, as positions.js reads them)
// and altitude (m, -1000 to 100000 as api/formats/geodetic.cpp checks it; empty = 0), applied when a
// field is committed (Enter or leaving it) with both latitude and longitude given, and a "Clear
// origin" button (emptying both latitude and longitude clears it too). A bad value is refused
// beside the fields with a message naming it, and nothing changes. Setting or clearing it keeps
// every position in the mission's local metres as it is; onChange() redraws the editor (the
// geographic view with an origin, the metric one without). refresh() fills the fields from the
// model (after a file or a loaded definition set the origin).
//
// createOriginField({model() -> model, onChange()}) -> {element, refresh()}
import { el } from '../dom.js';
import { fmtDeg, parseDegrees } from './positions.js';

export function createOriginField({ model, onChange }) {
  const input = (part, label, placeholder) => el('input', {
    type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', class: 'latlon-input',
    'aria-label': label, placeholder, dataset: { part }, 'data-testid': `origin-${part}`,
  });
  const lat = input('lat', 'Origin latitude (\u00b0)', 'lat \u00b0N');
  const lon = input('lon', 'Origin longitude (\u00b0)', 'lon \u00b0E');
  const alt = input('alt', 'Origin altitude (m)', 'alt m (0)');
  const error = el('div', { class: 'field-error origin-error', role: 'alert', 'data-testid': 'origin-error', hidden: true });
  const clearBtn = el('button', { type: 'button', class: 'small', 'data-testid': 'origin-clear', title: 'Remove the geodetic origin: the map in metres, positions in metres', onclick: () => clear() }, 'Clear origin');
  const element = el('div', { class: 'latlon-field field-group origin-field', 'data-pointer': '/origin', 'data-testid': 'origin-field' },
    el('div', { class: 'latlon-row origin-row' }, el('label', {}, 'lat', lat), el('label', {}, 'lon', lon), el('label', {}, 'alt', alt)),
    el('div', { class: 'row' }, clearBtn), error);

  function refuse(why, bad) {
    error.textContent = why ?? '';
    error.hidden = !why;
    for (const i of [lat, lon, alt]) i.setAttribute('aria-invalid', String(i === bad));
  }

  function clear() {
    refuse(null);
    lat.value = lon.value = alt.value = '';
    if (!model().def.origin) return;
    delete model().def.origin;
    onChange();
  }

  function commit() {
    const t = [lat.value.trim(), lon.value.trim(), alt.value.trim()];
    if (!t[0] && !t[1]) return clear();
    const a = t[0] ? parseDegrees(t[0], 'lat') : null;
    if (a?.error) return refuse(`Origin latitude: ${a.error}.`, lat);
    const b = t[1] ? parseDegrees(t[1], 'lon') : null;
    if (b?.error) return refuse(`Origin longitude: ${b.error}.`, lon);
    let h = 0;
    if (t[2]) {
      h = Number(t[2]);
      if (!Number.isFinite(h) || h < -1000 || h > 100000) return refuse(`Origin altitude: "${t[2]}" is not an altitude (-1000 to 100000 m).`, alt);
    }
    refuse(null);
    if (!a || !b) return; // the other one still to come
    const o = model().def.origin;
    if (o && o.lat === a.value && o.lon === b.value && (o.alt ?? 0) === h) return;
    model().def.origin = { lat: a.value, lon: b.value, alt: h };
    onChange();
  }
  for (const i of [lat, lon, alt]) i.addEventListener('change', commit);

  function refresh() {
    const o = model().def.origin;
    const busy = [lat, lon, alt].includes(document.activeElement);
    if (!busy) {
      lat.value = o ? fmtDeg(o.lat) : '';
      lon.value = o ? fmtDeg(o.lon) : '';
      alt.value = o ? String(o.alt ?? 0) : '';
    }
    clearBtn.disabled = !o;
    if (o && !busy) refuse(null);
  }

  refresh();
  return { element, refresh };
}
