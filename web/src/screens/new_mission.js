// The new-mission screen (#/new, #/new?scenario=NAME): the operator draws the workspace
// (the rectangle and, optionally, the search-area polygon in it), the prior clusters (and,
// for a simulated mission, optionally another truth), places the agent (or a team of up to
// eight aircraft), sets the parameters, and creates the mission (POST /missions), as a draft or started at once
// (POST /missions/ID/start). The geodetic origin is typed in its own field group
// (editor/origin_field.js), or set by a file or a loaded definition. A 422's JSON pointer puts the server's detail beside the
// field it names.
//
// Test hook while mounted, once the map has its size and first fit: window.__unisatEditor =
// {toScreen([x, y]) -> [clientX, clientY],
// latLonToScreen(lat, lon) -> [clientX, clientY] (with an origin), plane() -> 'mercator'|'metric',
// toWorld([clientX, clientY]) -> [x, y], clusters() and truthClusters() (as sent to the API),
// definition() (the body of POST /missions), select(index, layer), boundary() (the search
// area's vertices or null), workspace() ({width, height}), setTool(id), load(definition)
// (fills the editor as a scenario's Load does, e.g. with a stored mission's definition),
// origin() (the geodetic origin or null), importFile(File) (as a dropped file),
// activeAircraft() (the team's aircraft the Agent tool places)}.
import { el } from '../dom.js';
import { ApiError, get, post } from '../api.js';
import { createModel, definition, hasRandomClusters, isLive, loadDefinition, toApi, fromApi } from '../editor/model.js';
import { createMapEditor } from '../editor/map_editor.js';
import { createClusterPanel } from '../editor/cluster_panel.js';
import { createParamsForm } from '../editor/params_form.js';
import { createTeamPanel } from '../editor/team_panel.js';
import { aircraftName } from '../editor/team.js';
import { fmtDeg } from '../editor/positions.js';
import { createFieldErrors } from '../editor/field_errors.js';
import { createOriginField } from '../editor/origin_field.js';
import { applyImport, describeHoles, describeImport, planImport, readGeoFile } from '../editor/geo_file.js';
import '../editor/editor.css';

export function mountNewMission(root, { query = {} } = {}) {
  let mounted = true;
  const model = createModel();
  let layer = 'prior';
  let selected = null;
  let aircraft = 0; // the team's aircraft the Agent tool places
  let busy = false;
  let scenarios = [];

  const clusters = () => (layer === 'truth' ? model.truth : model.prior);
  const base = () => (layer === 'truth' ? '/truth/clusters' : '/clusters');
  const otherLayer = () => {
    if (isLive(model) || hasRandomClusters(model) || model.truthMode !== 'other') return [];
    return layer === 'truth' ? model.prior : model.truth;
  };

  // ---- layout -------------------------------------------------------------------------

  const banner = el('div', { class: 'error-banner', 'data-testid': 'form-error', role: 'alert', hidden: true });
  const status = el('div', { class: 'status-line muted', role: 'status', 'aria-live': 'polite' });
  const scenarioSelect = el('select', { 'aria-label': 'Built-in scenario', 'data-testid': 'scenario-select' }, el('option', { value: '' }, 'loading\u2026'));
  const loadBtn = el('button', { type: 'button', 'data-testid': 'scenario-load', title: 'Fill the whole editor from the scenario (clusters, truth, parameters)', onclick: () => loadScenario(scenarioSelect.value) }, 'Load');
  const startAsIsBtn = el('button', { type: 'button', 'data-testid': 'scenario-start', title: 'Create and start {scenario: NAME} with the planner, seed and speed of the form', onclick: () => startScenario(scenarioSelect.value) }, 'Start as is');
  const scenarioNote = el('div', { class: 'muted scenario-note' });
  const geoInput = el('input', { type: 'file', accept: '.geojson,.json,.kml,.gpx', hidden: true, 'data-testid': 'geo-file' });
  const geoBtn = el('button', { type: 'button', 'data-testid': 'geo-open', title: 'Open a GeoJSON, KML or GPX file (or drop it on this screen): its polygons become the search area or clusters, its points Gaussian clusters', onclick: () => geoInput.click() }, 'Open file\u2026');
  const geoMode = el('select', { 'data-testid': 'geo-polygons', 'aria-label': 'What the file\u2019s polygons become' },
    el('option', { value: 'area' }, 'first polygon = search area'), el('option', { value: 'clusters' }, 'polygons = uniform clusters'));
  const geoNote = el('div', { class: 'muted scenario-note', 'data-testid': 'geo-origin' });
  // what a file could not bring (its polygons' holes): stays until the next file or dismissed
  const geoNotice = el('div', { class: 'note geo-notice', role: 'alert', 'data-testid': 'geo-notice', hidden: true });
  const showNotice = (text) => {
    geoNotice.replaceChildren(...(text ? [el('span', {}, text), el('button', { type: 'button', class: 'small', 'aria-label': 'Dismiss', onclick: () => { geoNotice.hidden = true; } }, 'OK')] : []));
    geoNotice.hidden = !text;
  };
  // With an origin, positions (agent start, means, vertices) are typed as latitude and
  // longitude or as the mission's metres (editor/positions.js); the API takes metres either way.
  const positionsSelect = el('select', { 'data-testid': 'positions-mode', 'aria-label': 'Positions typed as' },
    el('option', { value: 'latlon' }, 'latitude / longitude'), el('option', { value: 'metres' }, 'metres (x east, y north)'));
  const positionsRow = el('label', { class: 'row positions-mode', hidden: true }, el('span', { class: 'muted' }, 'Positions in'), positionsSelect);
  positionsSelect.addEventListener('change', () => {
    model.positions = positionsSelect.value;
    form.refresh();
    panel.render();
    team.render();
    placeErrors();
  });
  const draftBtn = el('button', { type: 'button', 'data-testid': 'create-draft', onclick: () => submit(false), title: 'POST /missions: the mission stays a draft' }, 'Create draft');
  const startBtn = el('button', { type: 'button', class: 'primary', 'data-testid': 'create-start', onclick: () => submit(true), title: 'Create the mission and start it' }, 'Create and start');

  // ---- parts --------------------------------------------------------------------------

  let map = null;
  let panel = null;
  let form = null;
  let team = null;
  let errors = null;

  function placeErrors() {
    errors.place((ptr) => panel.slotFor(ptr));
  }

  function clearErrors(ptr) {
    if (errors.clear(ptr)) placeErrors();
  }

  function select(i, opts = {}) {
    selected = i;
    panel.render();
    map.render();
    placeErrors();
    if (opts.keepFocus) {
      const input = panel.element.querySelector(`input[data-pointer="${base()}/${i}/name"]`);
      if (input) {
        input.focus();
        input.setSelectionRange(input.value.length, input.value.length);
      }
    }
  }

  function setLayer(l) {
    layer = l;
    selected = null;
    map.setTool(map.tool());
    panel.render();
    placeErrors();
  }

  let basemaps = []; // GET /api/v1/basemaps
  const basemapFor = (o) => basemaps.find((b) => o.lon >= b.bounds[0] && o.lon <= b.bounds[2] && o.lat >= b.bounds[1] && o.lat <= b.bounds[3]) ?? basemaps[0] ?? null;
  map = createMapEditor({
    model,
    basemap: () => (model.def.origin ? basemapFor(model.def.origin) : null),
    layer: () => layer,
    // The placeholder cluster of random_clusters is not drawn: the clusters come per run.
    clusters: () => (hasRandomClusters(model) ? [] : clusters()),
    inactive: otherLayer,
    selected: () => selected,
    select: (i) => { selected = i; panel.render(); placeErrors(); },
    clustersEditable: () => !hasRandomClusters(model),
    activeAircraft: () => aircraft,
    selectAircraft(i) {
      aircraft = i;
      team.render();
    },
    changed(kind, i) {
      if (kind === 'geometry') {
        panel.refreshSelected();
        clearErrors(`${base()}/${i}/spatial`);
      } else if (kind === 'add' || kind === 'remove') {
        panel.render();
        errors.clear(base());
        placeErrors();
      } else if (kind === 'agent') {
        team.refresh();
        clearErrors(`${i ? `/agents/${i}` : '/agent'}/start`);
        if (!i) clearErrors('/agents/0/start');
      } else if (kind === 'workspace') {
        form.refresh();
        clearErrors('/workspace');
      }
    },
  });

  panel = createClusterPanel({
    model: () => model,
    layer: () => layer,
    setLayer,
    clusters,
    selected: () => selected,
    select,
    base,
    remove(i) {
      clusters().splice(i, 1);
      selected = null;
      panel.render();
      map.render();
      errors.clear(base());
      placeErrors();
    },
    changed(kind, i, ptr) {
      map.render();
      if (kind === 'cardinality') panel.refreshSelected();
      clearErrors(ptr);
    },
    setTruthMode(mode) {
      model.truthMode = mode;
      if (mode === 'other' && !model.truth.length) model.truth = model.prior.map((c) => fromApi(toApi(c)));
      if (mode === 'prior') layer = 'prior';
      selected = null;
      panel.render();
      map.render();
      clearErrors('/truth');
    },
    dropRandomClusters() {
      delete model.def.random_clusters;
      panel.render();
      map.render();
      clearErrors('/random_clusters');
    },
  });

  form = createParamsForm({
    model: () => model,
    onDrawArea: () => map.setTool('area'),
    onChange(ptr) {
      // the rectangle and its search area are checked together (every vertex inside it)
      clearErrors(ptr.startsWith('/workspace/') ? '/workspace' : ptr);
      if (ptr === '/source') {
        if (isLive(model)) layer = 'prior';
        selected = layer === 'prior' ? selected : null;
        panel.render();
        placeErrors();
      }
      map.render();
    },
  });
  const placeAircraft = (i) => {
    aircraft = i;
    map.setTool('agent');
    map.message(`Click the map where ${aircraftName(model, i) || 'the aircraft'} starts.`);
  };
  team = createTeamPanel({
    model: () => model,
    active: () => aircraft,
    setActive(i) { aircraft = i; },
    place: placeAircraft,
    changed(kind, i, ptr) {
      map.render();
      if (kind === 'add' || kind === 'remove' || kind === 'pointers') {
        // the team's pointers changed (/agent <-> /agents/I, or the indices): its errors go
        if (kind !== 'pointers') team.render();
        errors.clear('/agent');
        errors.clear('/agents');
        placeErrors();
        if (kind === 'add') {
          team.element.querySelector(`[data-testid=aircraft][data-index="${i}"]`)?.scrollIntoView({ block: 'nearest' });
          placeAircraft(i);
        }
      } else clearErrors(ptr);
    },
  });
  // The origin typed: the editor goes to the geographic view (or back to the metric one);
  // every position stays in the mission's local metres.
  const originField = createOriginField({
    model: () => model,
    onChange() {
      showOrigin();
      form.refresh();
      team.render();
      panel.render();
      map.render();
      errors.clear('/origin');
      placeErrors();
      const o = model.def.origin;
      status.textContent = o ? `Origin set to ${fmtDeg(o.lat)}, ${fmtDeg(o.lon)}, ${o.alt ?? 0} m.` : 'Origin cleared: the map and positions in metres.';
    },
  });
  errors = createFieldErrors({ root, banner });

  const panelEl = el('aside', { class: 'nm-panel', 'aria-label': 'Mission definition' },
    el('div', { class: 'nm-scroll' },
      banner,
      el('section', { class: 'nm-section scenario-bar' },
        el('h3', {}, 'Built-in scenario'),
        el('div', { class: 'row' }, scenarioSelect, loadBtn, startAsIsBtn),
        scenarioNote),
      el('section', { class: 'nm-section geo-import' },
        el('h3', {}, 'Areas from a file'),
        el('div', { class: 'row' }, geoBtn, geoMode, geoInput),
        geoNote, geoNotice),
      el('section', { class: 'nm-section origin-section' },
        el('h3', {}, 'Origin'),
        el('p', { class: 'muted scenario-note' }, 'The geodetic origin (WGS84) of the workspace\u2019s south-west corner: with it the map is drawn over the basemap and positions are typed as latitude and longitude.'),
        originField.element, positionsRow),
      el('section', { class: 'nm-section' }, el('h3', {}, 'Clusters'), panel.element),
      el('section', { class: 'nm-section' }, el('h3', {}, 'Team'), team.element),
      el('section', { class: 'nm-section' }, el('h3', {}, 'Parameters'), form.element)),
    el('div', { class: 'nm-actions' }, status, el('div', { class: 'row' }, draftBtn, startBtn)));

  const screen = el('div', { class: 'new-mission' }, el('div', { class: 'nm-map' }, map.element), panelEl);
  root.append(screen);
  panel.render();

  // ---- actions ------------------------------------------------------------------------

  function setBusy(b, text = '') {
    busy = b;
    for (const btn of [draftBtn, startBtn, startAsIsBtn, loadBtn]) btn.disabled = b;
    status.textContent = text;
  }

  function showBanner(text, extra) {
    banner.replaceChildren(el('div', {}, text), extra ?? null);
    banner.hidden = false;
    banner.scrollIntoView({ block: 'nearest' });
  }

  // Puts the server's error beside its field: selects the cluster it names first.
  function showProblem(e) {
    const detail = e.problem?.detail || e.message;
    const ptr = e.pointer;
    if (!(e instanceof ApiError) || !ptr || !ptr.startsWith('/') || e.status !== 422) {
      showBanner(`${e.status ? `${e.status} ` : ''}${detail}`);
      return;
    }
    const m = ptr.match(/^(\/truth)?\/clusters\/(\d+)/);
    if (m) {
      const l = m[1] ? 'truth' : 'prior';
      const list = l === 'truth' ? model.truth : model.prior;
      if (list[Number(m[2])]) {
        layer = l;
        selected = Number(m[2]);
        panel.render();
        map.render();
      }
    }
    errors.set(ptr, detail);
    placeErrors();
    const span = root.querySelector(`.field-error[data-pointer="${CSS.escape(ptr)}"]`);
    const details = span?.closest('details');
    if (details) details.open = true;
    span?.scrollIntoView({ block: 'center' });
  }

  async function submit(start) {
    if (busy) return;
    errors.clear();
    placeErrors();
    setBusy(true, 'Creating the mission\u2026');
    let mission;
    try {
      mission = await post('/missions', definition(model));
    } catch (e) {
      setBusy(false);
      if (mounted) showProblem(e);
      return;
    }
    if (start) {
      setBusy(true, 'Starting\u2026');
      try {
        await post(`/missions/${mission.id}/start`);
      } catch (e) {
        setBusy(false);
        if (mounted) showBanner(`Mission ${mission.id} was created but did not start: ${e.message}`, el('a', { href: `#/missions/${mission.id}` }, 'Open the draft'));
        return;
      }
    }
    setBusy(false);
    if (mounted) location.hash = `#/missions/${mission.id}`;
  }

  async function startScenario(name) {
    if (busy || !name) return;
    errors.clear();
    placeErrors();
    const body = { scenario: name };
    for (const k of ['planner', 'seed', 'speed']) if (model.def[k] !== undefined) body[k] = model.def[k];
    setBusy(true, `Starting scenario ${name}\u2026`);
    try {
      const mission = await post('/missions', body);
      await post(`/missions/${mission.id}/start`);
      if (mounted) location.hash = `#/missions/${mission.id}`;
    } catch (e) {
      if (mounted) showProblem(e);
    } finally {
      setBusy(false);
    }
  }

  function showOrigin() {
    const o = model.def.origin;
    positionsRow.hidden = !o;
    positionsSelect.value = model.positions === 'metres' ? 'metres' : 'latlon';
    originField.refresh();
    geoNote.textContent = o ? `Origin ${(+o.lat).toFixed(6)}, ${(+o.lon).toFixed(6)} (the workspace's south-west corner); GeoJSON, KML and GPX (.geojson, .kml, .gpx) open or drop here.`
      : 'No geodetic origin: type it below, or a GeoJSON, KML or GPX file (open it or drop it here) sets it.';
  }

  // A dropped or opened file: everything is checked before anything changes.
  async function importGeoFile(file) {
    if (!file || busy) return;
    try {
      const fc = await readGeoFile(file);
      const plan = planImport(file.name, fc, model, geoMode.value);
      applyImport(plan, model);
      showAll();
      showOrigin();
      status.textContent = describeImport(file.name, plan);
      showNotice(describeHoles(file.name, plan));
      screen.dataset.imported = file.name;
    } catch (e) {
      showBanner(e.message);
    }
  }

  function describeScenario(name) {
    const sc = scenarios.find((x) => x.name === name);
    if (!sc) return '';
    const d = sc.definition;
    if (d.random_clusters) return 'Draws its clusters at random for every run (no clusters to edit).';
    const n = d.clusters?.length ?? 0;
    return `${n} cluster${n === 1 ? '' : 's'}${d.truth ? ', with its own truth' : ', truth = prior'}${d.random_start ? ', random agent start' : ''}${d.workspace?.boundary ? `, a search area of ${d.workspace.boundary.length} vertices` : ''}.`;
  }

  function loadScenario(name) {
    const sc = scenarios.find((x) => x.name === name);
    if (!sc) {
      showBanner(`There is no built-in scenario "${name}".`);
      return;
    }
    load(sc.definition, sc.name);
    showOrigin();
    screen.dataset.scenario = sc.name;
    status.textContent = `Loaded scenario ${sc.name}.`;
  }

  // Fills the whole editor from a definition (its search area included).
  function load(def, scenarioName) {
    loadDefinition(model, def, scenarioName);
    showAll();
  }

  // After the model changed as a whole: the prior layer, no selection or errors, the form,
  // the panel and the map redrawn and fitted.
  function showAll() {
    layer = 'prior';
    selected = null;
    aircraft = 0;
    errors.clear();
    banner.hidden = true;
    form.refresh();
    team.render();
    panel.render();
    map.fit();
    placeErrors();
  }

  geoInput.addEventListener('change', () => {
    const f = geoInput.files?.[0];
    geoInput.value = '';
    importGeoFile(f);
  });
  screen.addEventListener('dragover', (e) => {
    if ([...(e.dataTransfer?.types ?? [])].includes('Files')) {
      e.preventDefault();
      screen.classList.add('is-drop-target');
    }
  });
  screen.addEventListener('dragleave', (e) => {
    if (e.target === screen || !screen.contains(e.relatedTarget)) screen.classList.remove('is-drop-target');
  });
  screen.addEventListener('drop', (e) => {
    const f = e.dataTransfer?.files?.[0];
    if (!f) return;
    e.preventDefault();
    screen.classList.remove('is-drop-target');
    importGeoFile(f);
  });
  showOrigin();

  scenarioSelect.addEventListener('change', () => { scenarioNote.textContent = describeScenario(scenarioSelect.value); });

  get('/basemaps').then((b) => {
    if (!mounted) return;
    basemaps = b.basemaps ?? [];
    map.render();
  }).catch(() => { /* no basemaps: the metric map */ });

  (async () => {
    try {
      const data = await get('/scenarios');
      if (!mounted) return;
      scenarios = data.scenarios ?? [];
      scenarioSelect.replaceChildren(...scenarios.map((sc) => el('option', { value: sc.name }, sc.name)));
      const want = query.scenario;
      if (want) {
        scenarioSelect.value = want;
        loadScenario(want);
      }
      scenarioNote.textContent = describeScenario(scenarioSelect.value);
    } catch (e) {
      if (!mounted) return;
      scenarioSelect.replaceChildren(el('option', { value: '' }, 'unavailable'));
      showBanner(`Could not load the built-in scenarios: ${e.message}`);
    }
  })();

  // The hook appears once the map is laid out and fitted, so that a test's toScreen is where
  // the map draws (before the first fit it is an unsized view).
  const hook = {
    toScreen: (p) => map.toScreen(p),
    toWorld: (p) => map.toWorld(p),
    latLonToScreen: (lat, lon) => map.latLonToScreen(lat, lon),
    plane: () => map.plane(),
    clusters: () => model.prior.map(toApi),
    truthClusters: () => model.truth.map(toApi),
    definition: () => definition(model),
    select(i, l = 'prior') {
      if (l !== layer) setLayer(l);
      select(i);
    },
    boundary: () => (model.def.workspace?.boundary ? structuredClone(model.def.workspace.boundary) : null),
    workspace: () => ({ width: model.def.workspace?.width, height: model.def.workspace?.height }),
    setTool: (id) => map.setTool(id),
    load: (def) => {
      load(def);
      showOrigin();
    },
    origin: () => (model.def.origin ? { ...model.def.origin } : null),
    importFile: (file) => importGeoFile(file),
    activeAircraft: () => aircraft,
  };
  map.ready.then(() => { if (mounted) window.__unisatEditor = hook; });

  return () => {
    mounted = false;
    map.destroy();
    delete window.__unisatEditor;
  };
}
