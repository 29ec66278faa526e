// The team panel of the mission editor: one row per aircraft (team.js) with its colour, name,
// start x and y, speed and headings, its own sensor when "Own sensor" is ticked (P_D, r_in,
// r_out, noise, clutter: the mission's sensor's fields, starting from the mission's values;
// unticked, it flies the mission's), a button that places its start on the map (the Agent
// tool) and one that removes it; "Add aircraft" adds one (at most 8). Every input carries the
// JSON pointer of its field in the definition sent (/agent/... for the one agent,
// /agents/I/... for a team), so that the server's field errors show beside it. With a
// geodetic origin each aircraft's start is typed as latitude and longitude (positions.js, as
// the one agent's was; stored as local metres, shown beside) unless the positions are
// switched to metres. The active aircraft (its row highlighted) is the one the map's Agent
// tool places.
//
// ctx: {model(), active() -> index, setActive(i), place(i) (the Agent tool for aircraft i),
//       changed(kind, i, pointer)}; kinds: name, params, add, remove, pointers (a rename
//       turned the one agent into a team of one or back: every field's pointer changed).
// -> {element, render() (after the team changed), refresh() (values after a drag on the map)}
import { el } from '../dom.js';
import { getAt, setAt } from './pointer.js';
import { latLonField, latLonMode } from './positions.js';
import { MAX_AIRCRAFT, addAircraft, aircraftColor, aircraftCount, aircraftParams, aircraftPointer, isTeam, removeAircraft } from './team.js';
import './team.css';

const FIELDS = [
  { key: '/start/0', label: 'Start x (m)', step: 1 },
  { key: '/start/1', label: 'Start y (m)', step: 1 },
  { key: '/speed', label: 'Speed (m/s)', min: 0, step: 1 },
  { key: '/headings', label: 'Headings', min: 1, max: 360, step: 1, title: 'Headings it may fly (plus "stay"), in 1..360' },
];

// An aircraft's own sensor: the fields of the mission's (params_form.js), pointers into the
// aircraft's team entry (team.js), which holds its `sensor`.
const SENSOR_FIELDS = [
  { key: '/sensor/p_d', label: 'P_D', min: 0, max: 1, step: 0.01, title: 'Detection probability inside r_in, in (0, 1]' },
  { key: '/sensor/r_in', label: 'r_in (m)', min: 0, step: 1, title: 'Full-detection radius' },
  { key: '/sensor/r_out', label: 'r_out (m)', min: 0, step: 1, title: 'Field-of-view radius (>= r_in)' },
  { key: '/sensor/sigma', label: 'Sigma (m)', min: 0, step: 0.5, title: 'Measurement noise sigma' },
  { key: '/sensor/clutter_rate', label: 'Clutter', min: 0, step: 0.01, title: 'Mean false detections per scan' },
];

// The test id of a start typed as lat/lon: latlon-agent-start (the one agent's, as before
// teams), latlon-agents-I-start (aircraft I of a team).
const latLonTestId = (ptr) => `latlon${ptr.replace(/\//g, '-')}`;

const LONE_COLOR = '#2e7d32'; // the editor's colour of the one agent (editor.css)

export function createTeamPanel(ctx) {
  const element = el('div', { class: 'team-panel', 'data-testid': 'team-panel' });
  const list = el('div', { class: 'team-list' });
  const addBtn = el('button', {
    type: 'button', dataset: { action: 'add-aircraft' }, 'data-testid': 'add-aircraft',
    title: `Add an aircraft to the team (at most ${MAX_AIRCRAFT}); then click the map where it starts`,
    onclick: () => {
      const i = addAircraft(ctx.model());
      if (i === null) return;
      ctx.setActive(i);
      ctx.changed('add', i, '/agents');
    },
  }, 'Add aircraft');
  const note = el('p', { class: 'muted team-note' });
  element.append(list, el('div', { class: 'row' }, addBtn), note);
  let fields = []; // [{input, i, key, of}]: key, a pointer into of(model, i), is also the field's pointer below the aircraft's
  let names = []; // [{input, i}]
  let starts = []; // [{field (positions.js), i}]: the starts typed as lat/lon
  let owns = []; // [{box, group, i}]: the "Own sensor" boxes and their field groups
  let rows = [];

  function activate(i) {
    if (ctx.active() === i) return;
    ctx.setActive(i);
    sync();
  }

  function row(i) {
    const m = ctx.model();
    const name = el('input', {
      type: 'text', class: 'ac-name', autocomplete: 'off', spellcheck: 'false', value: m.team[i].name,
      'aria-label': `Name of aircraft ${i + 1}`,
      oninput: (e) => {
        const was = isTeam(m);
        m.team[i].name = e.target.value;
        sync();
        ctx.changed(isTeam(m) === was ? 'name' : 'pointers', i, `${aircraftPointer(m, i)}/name`);
      },
      onfocus: () => activate(i),
    });
    names.push({ input: name, i });
    // with an origin: the start as latitude and longitude, in place of its x and y fields
    const geo = latLonMode(m);
    let start = null;
    if (geo) {
      const ptr = () => `${aircraftPointer(m, i)}/start`;
      start = latLonField({
        label: 'Start', ptr: ptr(), testid: latLonTestId(ptr()),
        origin: () => m.def.origin,
        get: () => aircraftParams(m, i).start,
        set: (p) => {
          aircraftParams(m, i).start = p;
          ctx.changed('params', i, ptr());
        },
      });
      for (const input of start.element.querySelectorAll('input')) input.addEventListener('focus', () => activate(i));
      starts.push({ field: start, i });
    }
    // A number field of the aircraft's: `of(model, i)` the object its key points into (an
    // emptied field is deleted: the server's default; setAt creates the sensor on the first).
    const numberField = (f, of) => {
      const input = el('input', { type: 'number', step: f.step, min: f.min, max: f.max, title: f.title, onfocus: () => activate(i) });
      input.addEventListener('input', () => {
        setAt(of(m, i), f.key, input.value.trim() === '' ? undefined : Number(input.value));
        ctx.changed('params', i, `${aircraftPointer(m, i)}${f.key}`);
      });
      fields.push({ input, i, key: f.key, of });
      return el('label', {}, el('span', { class: 'ac-label' }, f.label), input);
    };
    const shown = geo ? FIELDS.filter((f) => !f.key.startsWith('/start/')) : FIELDS;
    // a field group: an error about one of its fields goes under the whole grid
    const grid = el('div', { class: `ac-grid field-group${geo ? ' two' : ''}` }, shown.map((f) => numberField(f, aircraftParams)));
    // its own sensor, or the mission's: a tick box, and the sensor's fields while it is ticked
    const own = !!m.team[i].sensor;
    const box = el('input', {
      type: 'checkbox', class: 'ac-own-sensor', checked: own, 'aria-label': `Aircraft ${i + 1} has a sensor of its own`,
      onfocus: () => activate(i),
      onchange: (e) => {
        const was = isTeam(m);
        if (e.target.checked) m.team[i].sensor = JSON.parse(JSON.stringify(m.def.sensor ?? {}));
        else delete m.team[i].sensor;
        render();
        ctx.changed(isTeam(m) === was ? 'params' : 'pointers', i, `${aircraftPointer(m, i)}/sensor`);
      },
    });
    const sensorGrid = el('div', { class: 'ac-grid ac-sensor field-group', hidden: !own },
      SENSOR_FIELDS.map((f) => numberField(f, (model, k) => model.team[k])));
    owns.push({ box, group: sensorGrid, i });
    const sensorRow = el('label', { class: 'ac-own', title: 'Ticked: this aircraft flies a sensor of its own (its rings on the map); else the mission\'s' },
      box, el('span', {}, 'Own sensor'));
    const swatch = el('span', { class: 'swatch ac-swatch', 'aria-hidden': 'true' });
    const r = el('div', {
      class: 'aircraft-item', 'data-testid': 'aircraft', dataset: { index: i },
      onclick: (e) => { if (!/^(INPUT|BUTTON)$/.test(e.target.tagName)) activate(i); },
    },
    el('div', { class: 'ac-head' },
      swatch,
      el('label', { class: 'ac-name-label' }, name),
      el('button', { type: 'button', class: 'small', title: 'Place its start on the map (the Agent tool)', 'aria-label': `Place aircraft ${i + 1} on the map`, dataset: { action: 'place-aircraft' }, onclick: () => { activate(i); ctx.place(i); } }, 'Place'),
      el('button', {
        type: 'button', class: 'icon danger', title: 'Remove the aircraft from the team', 'aria-label': `Remove aircraft ${i + 1}`, dataset: { action: 'remove-aircraft' },
        disabled: aircraftCount(m) < 2,
        onclick: () => { if (removeAircraft(m, i)) ctx.changed('remove', i, '/agents'); },
      }, '\u00d7')),
    start?.element ?? null,
    grid,
    sensorRow,
    sensorGrid);
    rows.push({ node: r, swatch, i });
    return r;
  }

  // Pointers, colours, the active row and the note: what a rename or a change of the team's
  // size changes without rebuilding the rows (which would lose the focus).
  function sync() {
    const m = ctx.model();
    for (const { input, i } of names) input.dataset.pointer = `${aircraftPointer(m, i)}/name`;
    for (const { input, i, key } of fields) input.dataset.pointer = `${aircraftPointer(m, i)}${key}`;
    for (const { group, i } of owns) group.dataset.pointer = `${aircraftPointer(m, i)}/sensor`;
    for (const { field, i } of starts) {
      const ptr = `${aircraftPointer(m, i)}/start`;
      field.element.dataset.pointer = ptr;
      field.element.dataset.testid = latLonTestId(ptr);
      const metres = field.element.querySelector('.latlon-metres');
      if (metres) metres.dataset.testid = `${latLonTestId(ptr)}-metres`;
    }
    for (const { node, swatch, i } of rows) {
      node.dataset.pointer = aircraftPointer(m, i);
      node.classList.toggle('active', ctx.active() === i);
      swatch.style.background = aircraftColor(m, i) ?? LONE_COLOR;
    }
    if (isTeam(m)) list.dataset.pointer = '/agents';
    else delete list.dataset.pointer;
    addBtn.disabled = aircraftCount(m) >= MAX_AIRCRAFT;
    note.textContent = aircraftCount(m) > 1
      ? `A team of ${aircraftCount(m)} on one belief, planned together. The Agent tool (S) places the highlighted aircraft.`
      : 'One aircraft. Add another to fly a team that shares one belief.';
  }

  // Every input from the model (but the one being typed in).
  function refresh() {
    const m = ctx.model();
    for (const { input, i, key, of } of fields) {
      if (document.activeElement === input) continue;
      const v = getAt(of(m, i), key);
      input.value = v === undefined || v === null ? '' : String(v);
    }
    for (const { input, i } of names) if (document.activeElement !== input) input.value = m.team[i]?.name ?? '';
    for (const { field } of starts) field.refresh();
  }

  function render() {
    fields = [];
    names = [];
    starts = [];
    owns = [];
    rows = [];
    const m = ctx.model();
    if (ctx.active() >= aircraftCount(m)) ctx.setActive(aircraftCount(m) - 1);
    list.replaceChildren(...m.team.map((_, i) => row(i)));
    sync();
    refresh();
  }

  render();
  return { element, render, refresh };
}
