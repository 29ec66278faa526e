// The mission's definition as the map needs it: workspace (the rectangle and its search-area
// polygon, `boundary`, or null), prior clusters, sensor radii, the step length dt and, for a
// team ("agents" of more than one), each aircraft's name, start and sensor radii (its own
// sensor or the mission's). From
// GET /missions/ID/definition (the stored definition with defaults filled in); a server
// without that route falls back to the built-in scenario the mission came from, then to the
// documented defaults.
import { ApiError, get } from '../api.js';

const DEFAULTS = { workspace: { width: 1216, height: 1230 }, sensor: { r_in: 80, r_out: 120 }, dt: 1 };

// The search area's vertices as numbers, or null when there is none (or it is not a polygon).
function boundaryOf(b) {
  if (!Array.isArray(b) || b.length < 3) return null;
  const vs = b.map((p) => [Number(p?.[0]), Number(p?.[1])]);
  return vs.every(([x, y]) => Number.isFinite(x) && Number.isFinite(y)) ? vs : null;
}

const radii = (sensor, or) => ({
  r_in: Number.isFinite(sensor?.r_in) ? sensor.r_in : or.r_in,
  r_out: Number.isFinite(sensor?.r_out) ? sensor.r_out : or.r_out,
});

export function normalise(def) {
  const ws = def?.workspace ?? {};
  const sensor = radii(def?.sensor, DEFAULTS.sensor);
  const agents = Array.isArray(def?.agents) && def.agents.length ? def.agents : null;
  return {
    raw: def ?? null,
    name: def?.name ?? null,
    workspace: {
      width: +ws.width || DEFAULTS.workspace.width,
      height: +ws.height || DEFAULTS.workspace.height,
      boundary: boundaryOf(ws.boundary),
    },
    clusters: def?.clusters ?? [],
    // the one agent's (a team of one may carry its own sensor)
    sensor: agents?.length === 1 ? radii(agents[0]?.sensor, sensor) : sensor,
    dt: +def?.motion?.dt > 0 ? +def.motion.dt : DEFAULTS.dt,
    agentStart: def?.agent?.start ?? agents?.[0]?.start ?? null,
    // a team of more than one, else null (a team of one is drawn as the one agent)
    team: agents && agents.length > 1
      ? agents.map((a, i) => ({ name: String(a?.name ?? `uav${i + 1}`), start: a?.start ?? null, sensor: radii(a?.sensor, sensor) }))
      : null,
    origin: Number.isFinite(def?.origin?.lat) && Number.isFinite(def?.origin?.lon) ? def.origin : null,
  };
}

export async function loadDefinition(id, mission) {
  try {
    return normalise(await get(`/missions/${encodeURIComponent(id)}/definition`));
  } catch (e) {
    if (!(e instanceof ApiError) || e.status !== 404) throw e;
  }
  if (mission?.scenario) {
    try {
      const list = await get('/scenarios');
      const s = list.scenarios?.find((x) => x.name === mission.scenario);
      if (s) return normalise(s.definition);
    } catch {
      // fall through to the defaults
    }
  }
  return normalise(null);
}
