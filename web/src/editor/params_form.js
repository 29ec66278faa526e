// The parameters form of the mission editor: one input per definition field, each carrying
// data-pointer (its JSON pointer in the definition), filled from and written to model.def.
// An emptied number field is left out of the body (the server's default applies). The
// search area (workspace.boundary) is drawn on the map; its row shows it in a few words and its
// vertices as text that may be edited ("x y; ..." in metres, or "lat lon; ..." with an origin),
// with buttons to draw (onDrawArea()) and clear it, and is where its field errors go. The
// aircraft (start, speed, headings; with a geodetic origin the start typed as latitude and
// longitude, positions.js) are the team panel's (team_panel.js).
//
// createParamsForm({model, onChange(pointer), onDrawArea()}) -> {element, refresh(), update()}
import { el } from '../dom.js';
import { getAt, setAt } from './pointer.js';
import { DEFAULTS, PLANNERS } from './model.js';
import { boxOf, describeArea, polygonProblem } from './geometry.js';
import { formatLatLonVertices, latLonMode, parseLatLonVertices } from './positions.js';

const simulated = (m) => m.def.source !== 'live';

const SECTIONS = [
  { title: 'Mission', fields: [
    { ptr: '/name', label: 'Name', type: 'text' },
    { ptr: '/source', label: 'Source', type: 'select', options: ['simulated', 'live'] },
    { ptr: '/duration', label: 'Duration (steps)', type: 'int', min: 1 },
    { ptr: '/speed', label: 'Speed (ticks/s)', type: 'number', min: 0, step: 1, title: '0 = as fast as possible', when: simulated },
    { ptr: '/seed', label: 'Seed', type: 'int', min: 0 },
    { ptr: '/random_start', label: 'Random agent start', type: 'checkbox', when: simulated, title: 'The agent starts at a uniform random point (agent start ignored)' },
  ] },
  { title: 'Workspace (m)', fields: [
    { ptr: '/workspace/width', label: 'Width', type: 'number', min: 0, step: 1 },
    { ptr: '/workspace/height', label: 'Height', type: 'number', min: 0, step: 1 },
    { ptr: '/workspace/boundary', label: 'Search area', type: 'area', title: 'The polygon the agent searches and the objects stay in; none = the whole rectangle' },
  ] },
  { title: 'Sensor', fields: [
    { ptr: '/sensor/p_d', label: 'P_D', type: 'number', min: 0, max: 1, step: 0.01, title: 'Detection probability inside r_in, in (0, 1]' },
    { ptr: '/sensor/r_in', label: 'r_in (m)', type: 'number', min: 0, step: 1, title: 'Full-detection radius' },
    { ptr: '/sensor/r_out', label: 'r_out (m)', type: 'number', min: 0, step: 1, title: 'Field-of-view radius (>= r_in)' },
    { ptr: '/sensor/sigma', label: 'Noise sigma (m)', type: 'number', min: 0, step: 0.5 },
    { ptr: '/sensor/clutter_rate', label: 'Clutter rate', type: 'number', min: 0, step: 0.01, title: 'Mean false detections per scan' },
  ] },
  { title: 'Planner', fields: [
    { ptr: '/planner', label: 'Planner', type: 'select', options: PLANNERS },
    { ptr: '/planner_params/horizon', label: 'Horizon (steps)', type: 'int', min: 1 },
    { ptr: '/planner_params/sample_interval', label: 'Sample interval', type: 'int', min: 1 },
    { ptr: '/planner_params/replan_interval', label: 'Replan interval', type: 'int', min: 1 },
    { ptr: '/planner_params/grid_cell', label: 'Grid cell (m)', type: 'number', min: 1, step: 1, when: (m) => String(m.def.planner).startsWith('multiobjective') },
    { ptr: '/planner_params/lane_spacing', label: 'Lane spacing (m)', type: 'number', min: 0, step: 1, title: '0 = 2 r_in', when: (m) => m.def.planner === 'lawnmower' },
  ] },
  { title: 'Filter and dynamics', fields: [
    { ptr: '/filter/particles', label: 'Particles', type: 'int', min: 1 },
    { ptr: '/filter/max_hypotheses', label: 'Max hypotheses', type: 'int', min: 1 },
    { ptr: '/survival', label: 'Survival P_S', type: 'number', min: 0, max: 1, step: 0.01 },
    { ptr: '/birth/enabled', label: 'Adaptive birth', type: 'checkbox' },
    { ptr: '/birth/r_b', label: 'Birth r_b', type: 'number', min: 0, max: 1, step: 0.01, when: (m) => m.def.birth?.enabled !== false },
    { ptr: '/birth/lambda_b', label: 'Births per scan λ_B', type: 'number', min: 0, step: 0.05, title: 'Expected objects entering per scan, spread over the detections no track explains (empty: 0.2)', when: (m) => m.def.birth?.enabled !== false && m.def.birth?.rule !== 'per_measurement' },
    { ptr: '/birth/learn_places', label: 'Learn birth places', type: 'checkbox', title: 'Where births became tracks, objects are expected to enter again: each learnt place is a birth in every prediction, so an object entering there is a track at its first detection', when: (m) => m.def.birth?.enabled !== false },
    { ptr: '/motion/sigma', label: 'Motion sigma', type: 'number', min: 0, step: 0.1, title: 'Process noise (m per step for a random walk)' },
  ] },
];

const idOf = (ptr) => `f${ptr.replace(/[^a-z0-9]+/gi, '-')}`;

export function createParamsForm({ model, onChange, onDrawArea = () => {} }) {
  const rows = [];

  function readInput(f, input) {
    if (f.type === 'checkbox') return input.checked;
    if (f.type === 'text' || f.type === 'select') return input.value;
    if (input.value.trim() === '') return undefined;
    return Number(input.value);
  }

  function writeInput(f, input) {
    const v = getAt(model().def, f.ptr);
    if (f.type === 'area') {
      input.querySelector('.area-summary').textContent = v?.length ? describeArea(v) : 'none (the whole rectangle)';
      input.querySelector('[data-action=clear-area]').disabled = !v?.length;
      const text = input.querySelector('textarea');
      const geo = latLonMode(model());
      text.setAttribute('aria-label', geo ? 'Search-area vertices: lat lon; lat lon; ...' : 'Search-area vertices: x y; x y; ... (m)');
      text.placeholder = geo ? 'lat lon; lat lon; lat lon' : 'x y; x y; x y (m)';
      if (document.activeElement !== text) {
        text.value = !v?.length ? '' : geo ? formatLatLonVertices(v, model().def.origin) : v.map((p) => `${+p[0].toFixed(2)} ${+p[1].toFixed(2)}`).join('; ');
      }
    } else if (f.type === 'checkbox') input.checked = f.ptr === '/birth/enabled' ? v !== false : !!v;
    else input.value = v === undefined || v === null ? '' : String(v);
  }

  const sections = SECTIONS.map((sec) => {
    const body = el('div', { class: 'form-grid' });
    for (const f of sec.fields) {
      const id = idOf(f.ptr);
      let input;
      if (f.type === 'select') input = el('select', { id }, f.options.map((o) => el('option', { value: o }, o)));
      else if (f.type === 'checkbox') input = el('input', { id, type: 'checkbox' });
      else if (f.type === 'text') input = el('input', { id, type: 'text', autocomplete: 'off' });
      else if (f.type === 'area') input = areaField(f, id);
      else input = el('input', { id, type: 'number', step: f.type === 'int' ? 1 : (f.step ?? 'any'), min: f.min, max: f.max });
      input.dataset.pointer = f.ptr;
      if (f.title) input.title = f.title;
      const handler = () => {
        setAt(model().def, f.ptr, readInput(f, input));
        update();
        onChange(f.ptr);
      };
      if (f.type !== 'area') input.addEventListener(f.type === 'select' || f.type === 'checkbox' ? 'change' : 'input', handler);
      const label = el('label', { for: id, title: f.title }, f.label);
      const row = el('div', { class: 'form-row' }, label, el('div', { class: 'form-input' }, input));
      rows.push({ f, input, row });
      body.append(row);
    }
    return el('details', { class: 'form-section', open: true }, el('summary', {}, sec.title), body);
  });

  // Not an input: a summary and two buttons, with data-pointer so that its errors go beside it.
  function areaField(f, id) {
    const clear = () => {
      setAt(model().def, f.ptr, undefined);
      refresh();
      onChange(f.ptr);
    };
    // the vertices typed: checked as the map's tool checks them, the rectangle grown to hold them
    const error = el('div', { class: 'field-error area-error', role: 'alert', hidden: true });
    const text = el('textarea', { rows: 2, spellcheck: 'false', class: 'vertices', 'data-testid': 'search-area-vertices' });
    const refuse = (why) => {
      error.textContent = why ? `Search-area vertices: ${why}.` : '';
      error.hidden = !why;
    };
    text.addEventListener('change', () => {
      if (!text.value.trim()) return refuse(null);
      let vs;
      if (latLonMode(model())) {
        const r = parseLatLonVertices(text.value, model().def.origin);
        if (r.error) return refuse(r.error);
        vs = r.value;
      } else {
        const parts = text.value.split(';').map((p) => p.trim()).filter(Boolean);
        vs = parts.map((p) => p.split(/[\s,]+/).filter(Boolean).map(Number));
        const bad = vs.findIndex((v) => v.length !== 2 || v.some((x) => !Number.isFinite(x)));
        if (bad >= 0) return refuse(`vertex ${bad + 1} ("${parts[bad]}") is not "x y" in metres`);
      }
      const west = vs.findIndex(([x, y]) => x < -1e-3 || y < -1e-3);
      if (west >= 0) return refuse(`vertex ${west + 1} lies ${vs[west][0] < -1e-3 ? 'west' : 'south'} of the origin (the workspace is anchored there)`);
      const problem = polygonProblem(vs);
      if (problem) return refuse(problem);
      refuse(null);
      const def = model().def;
      const w = def.workspace ?? (def.workspace = {});
      w.boundary = vs.map(([x, y]) => [Math.max(0, x), Math.max(0, y)]);
      const [, , xmax, ymax] = boxOf(w.boundary);
      w.width = Math.max(w.width ?? DEFAULTS.workspace.width, xmax);
      w.height = Math.max(w.height ?? DEFAULTS.workspace.height, ymax);
      refresh();
      onChange(f.ptr);
    });
    return el('div', { id, class: 'area-field', 'data-testid': 'search-area-field' },
      el('span', { class: 'area-summary', 'data-testid': 'search-area-summary' }),
      text, error,
      el('span', { class: 'area-buttons' },
        el('button', { type: 'button', class: 'small', title: 'Draw the search area on the map (A)', dataset: { action: 'draw-area' }, onclick: () => onDrawArea() }, 'Draw'),
        el('button', { type: 'button', class: 'small', title: 'Clear the search area: the whole rectangle is searched', dataset: { action: 'clear-area' }, onclick: clear }, 'Clear search area')));
  }

  const liveNote = el('p', { class: 'note', 'data-testid': 'live-note', hidden: true },
    'Live mission: no simulated truth. Scans (agent pose and detections) come through the API: POST /api/v1/missions/ID/scans; each scan makes a tick.');
  const element = el('div', { class: 'params-form' }, liveNote, sections);

  // Shows the fields that apply (planner-specific ones, simulated-only ones).
  function update() {
    for (const { f, row } of rows) row.hidden = f.when ? !f.when(model()) : false;
    liveNote.hidden = simulated(model());
  }

  // Fills every input from the model (but the one being typed in).
  function refresh() {
    for (const { f, input } of rows) if (document.activeElement !== input) writeInput(f, input);
    update();
  }

  refresh();
  return { element, refresh, update };
}
