// The mission's definition as the map needs it: workspace (the rectangle and its search-area
// polygon, `boundary`, or null), prior clusters, sensor radii and the step length dt. From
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

export function normalise(def) {
  const ws = def?.workspace ?? {};
  const sensor = def?.sensor ?? {};
  return {
    raw: def ?? null,
    name: def?.name ?? null,
    workspace: {
      width: +ws.width || DEFAULTS.workspace.width,
      height: +ws.height || DEFAULTS.workspace.height,
      boundary: boundaryOf(ws.boundary),
    },
    clusters: def?.clusters ?? [],
    sensor: {
      r_in: Number.isFinite(sensor.r_in) ? sensor.r_in : DEFAULTS.sensor.r_in,
      r_out: Number.isFinite(sensor.r_out) ? sensor.r_out : DEFAULTS.sensor.r_out,
    },
    dt: +def?.motion?.dt > 0 ? +def.motion.dt : DEFAULTS.dt,
    agentStart: def?.agent?.start ?? null,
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
