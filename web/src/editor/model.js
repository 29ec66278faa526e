// The editor's model of a CustomMissionDefinition: `def` holds every field but the clusters
// (the form's fields with the OpenAPI defaults filled in, plus whatever a loaded scenario
// had that the form does not show), and the prior and truth cluster lists in the API's own
// Cluster shape. Gaussian clusters also carry `axes` ({s1, s2, angle}), the editor's view of
// their covariance, so that dragging an axis past the other does not swap them.
import { axesFromCov, covFromAxes } from './geometry.js';
import { newTeam, putTeam, takeTeam } from './team.js';

// The defaults of api/routes/openapi.json (CustomMissionDefinition and its parts).
export const DEFAULTS = Object.freeze({
  name: 'mission',
  source: 'simulated',
  workspace: { width: 1216, height: 1230 },
  duration: 500,
  speed: 10,
  seed: 1,
  agent: { start: [600, 600], speed: 10, headings: 12 },
  sensor: { p_d: 0.8825, r_in: 80, r_out: 120, sigma: 5, clutter_rate: 0.01 },
  planner: 'unisat',
  planner_params: { horizon: 40, sample_interval: 10, replan_interval: 10, grid_cell: 20, lane_spacing: 0 },
  filter: { particles: 1000, max_hypotheses: 1000 },
  survival: 1,
  birth: { enabled: true, r_b: 0.05 },
  motion: { sigma: 0.1 },
});

export const PLANNERS = ['unisat', 'unisat-paper', 'unisat-tree', 'multiobjective', 'multiobjective-informed', 'lawnmower', 'random'];

const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));

function merge(base, over) {
  const out = clone(base);
  for (const [k, v] of Object.entries(over ?? {})) {
    if (v && typeof v === 'object' && !Array.isArray(v) && out[k] && typeof out[k] === 'object' && !Array.isArray(out[k])) out[k] = merge(out[k], v);
    else out[k] = clone(v);
  }
  return out;
}

// An editor cluster from an API cluster (deep copy).
export function fromApi(c) {
  const out = clone(c);
  if (out.spatial?.type === 'gaussian') out.axes = axesFromCov(out.spatial.cov);
  return out;
}

// The API cluster of an editor cluster.
export function toApi(c) {
  const out = { name: c.name, spatial: clone(c.spatial), cardinality: clone(c.cardinality) };
  if (out.name === undefined || out.name === '') delete out.name;
  return out;
}

// Sets a Gaussian cluster's axes and recomputes its covariance.
export function setAxes(c, axes) {
  const s1 = Math.max(axes.s1, 0.1);
  const s2 = Math.max(axes.s2, 0.1);
  c.axes = { s1, s2, angle: axes.angle };
  c.spatial.cov = covFromAxes(s1, s2, axes.angle);
}

export function newGaussian(name, mean, s1, s2, angle) {
  const c = { name, spatial: { type: 'gaussian', mean: [mean[0], mean[1]], cov: [[1, 0], [0, 1]] }, cardinality: [0.25, 0.5, 0.25] };
  setAxes(c, { s1, s2, angle });
  return c;
}

export function newPolygon(name, vertices) {
  return { name, spatial: { type: 'uniform_polygon', vertices: vertices.map((v) => [v[0], v[1]]) }, cardinality: [0.25, 0.5, 0.25] };
}

// A name not yet used in the list: "cluster3".
export function freshName(list, stem = 'cluster') {
  const used = new Set(list.map((c) => c.name));
  for (let i = list.length; ; ++i) if (!used.has(`${stem}${i}`)) return `${stem}${i}`;
}

export function createModel() {
  return {
    def: clone(DEFAULTS),
    prior: [],
    truth: [],
    truthMode: 'prior', // 'prior' (truth = prior, `truth` omitted) | 'other'
    team: newTeam(), // the aircraft (team.js); the first one's start, speed and headings are def.agent
    scenario: null, // the built-in scenario this was loaded from
  };
}

// Fills the model from a scenario (or any CustomMissionDefinition-like object).
export function loadDefinition(model, def, scenarioName) {
  const rest = clone(def);
  const clusters = rest.clusters ?? [];
  const truth = rest.truth?.clusters;
  delete rest.clusters;
  delete rest.truth;
  delete rest.scenario;
  model.team = takeTeam(rest);
  model.def = merge(DEFAULTS, rest);
  if (scenarioName) model.def.scenario_name = scenarioName;
  model.prior = clusters.map(fromApi);
  model.truth = (truth ?? []).map(fromApi);
  model.truthMode = truth ? 'other' : 'prior';
  model.scenario = scenarioName ?? null;
}

export const isLive = (model) => model.def.source === 'live';
export const hasRandomClusters = (model) => !!model.def.random_clusters && !isLive(model);

function prune(v) {
  if (Array.isArray(v)) return v.map(prune);
  if (v && typeof v === 'object') {
    const out = {};
    for (const [k, x] of Object.entries(v)) if (x !== undefined) out[k] = prune(x);
    return out;
  }
  return v;
}

// The body of POST /missions.
export function definition(model) {
  const body = prune(clone(model.def));
  body.clusters = model.prior.map(toApi);
  const pp = body.planner_params;
  if (pp) {
    if (!String(body.planner).startsWith('multiobjective')) delete pp.grid_cell;
    if (body.planner !== 'lawnmower') delete pp.lane_spacing;
  }
  if (body.random_start === false) delete body.random_start;
  if (isLive(model)) {
    delete body.truth;
    delete body.random_clusters;
    delete body.random_start;
  } else if (!body.random_clusters && model.truthMode === 'other') {
    body.truth = { clusters: model.truth.map(toApi) };
  }
  putTeam(model, body);
  return body;
}

// Expected value of a pmf.
export const expected = (pmf) => pmf.reduce((s, p, n) => s + n * (Number(p) || 0), 0);
