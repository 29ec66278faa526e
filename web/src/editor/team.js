// The mission editor's team of aircraft. model.team holds one entry per aircraft, in the
// team's order: {name, sensor? (its own sensor, kept as loaded), agent? ({start, speed,
// headings})}. The first aircraft's start, speed and headings are model.def.agent (what a
// one-agent definition sends as "agent", and what the rest of the editor already edits);
// every other aircraft's are its entry's `agent`. The definition sends "agents" once the team
// has more than one aircraft, or its one aircraft was renamed or has a sensor of its own
// (the server's own rule for writing a mission back), else "agent" as before teams.
import { agentColor, cssColor } from '../view/colors.js';

export const MAX_AIRCRAFT = 8; // Mission::kMaxAgents
export const DEFAULT_NAME = 'uav1'; // the server's name of a team of one's aircraft

export const newTeam = () => [{ name: DEFAULT_NAME }];

export const aircraftCount = (model) => model.team.length;

// Aircraft i's {start, speed, headings} (the object itself: edits go to the model).
export function aircraftParams(model, i) {
  if (i === 0) return model.def.agent ?? (model.def.agent = {});
  return model.team[i].agent;
}

export const aircraftName = (model, i) => model.team[i]?.name ?? '';

// The sensor whose rings the map draws around aircraft i: its own, else the mission's.
export const aircraftSensor = (model, i) => model.team[i]?.sensor ?? model.def.sensor ?? {};

export const isTeam = (model) => model.team.length > 1 || model.team[0].name !== DEFAULT_NAME || !!model.team[0].sensor;

// The JSON pointer of aircraft i in the definition sent: /agents/i, or /agent for the one agent.
export const aircraftPointer = (model, i) => (isTeam(model) ? `/agents/${i}` : '/agent');

// Aircraft i's colour on the editor's map: the live view's (colors.js) once there is a team
// of more than one; null for the one agent (the editor's own colour).
export const aircraftColor = (model, i) => (model.team.length > 1 ? cssColor(agentColor(i)) : null);

// A name not yet used in the team: "uav2".
function freshName(team) {
  const used = new Set(team.map((a) => a.name));
  for (let i = team.length + 1; ; ++i) if (!used.has(`uav${i}`)) return `uav${i}`;
}

// Adds an aircraft (at most MAX_AIRCRAFT) with the first one's speed and headings, starting
// 100 m east of the last one (inside the workspace); returns its index, or null when full.
export function addAircraft(model) {
  const n = model.team.length;
  if (n >= MAX_AIRCRAFT) return null;
  const lead = aircraftParams(model, 0);
  const last = aircraftParams(model, n - 1).start ?? lead.start ?? [0, 0];
  const w = model.def.workspace ?? {};
  const width = Number(w.width) || 0;
  const x = width > 0 && last[0] + 100 > width ? Math.max(0, last[0] - 100 * n) : last[0] + 100;
  model.team.push({ name: freshName(model.team), agent: { start: [x, last[1]], speed: lead.speed, headings: lead.headings } });
  return n;
}

// Removes aircraft i (never the last one left); the next one takes the first's place.
export function removeAircraft(model, i) {
  const team = model.team;
  if (team.length < 2 || !team[i]) return false;
  if (i === 0) {
    model.def.agent = team[1].agent;
    delete team[1].agent;
  }
  team.splice(i, 1);
  return true;
}

const pick = (a) => {
  const out = {};
  for (const k of ['start', 'speed', 'headings']) if (a?.[k] !== undefined) out[k] = JSON.parse(JSON.stringify(a[k]));
  return out;
};

// From a definition being loaded (a scenario, a stored mission): takes its "agents" out of
// `rest` (the first one's start, speed and headings becoming rest.agent) and returns the team.
export function takeTeam(rest) {
  const agents = Array.isArray(rest.agents) && rest.agents.length ? rest.agents : null;
  delete rest.agents;
  if (!agents) return newTeam();
  rest.agent = pick(agents[0]);
  return agents.map((a, i) => {
    const entry = { name: typeof a?.name === 'string' ? a.name : `uav${i + 1}` };
    if (a?.sensor) entry.sensor = JSON.parse(JSON.stringify(a.sensor));
    if (i > 0) entry.agent = pick(a);
    return entry;
  });
}

// Into the body of POST /missions (built from model.def, so body.agent is the first
// aircraft's): "agents" in place of "agent" for a team.
export function putTeam(model, body) {
  if (!isTeam(model)) return;
  const lead = body.agent ?? {};
  delete body.agent;
  body.agents = model.team.map((a, i) => {
    // an emptied field is left out (the server's default), an emptied start coordinate is
    // null (the server names it), as for the one agent
    const out = { name: a.name, ...pick(i === 0 ? lead : a.agent) };
    if (a.sensor) out.sensor = JSON.parse(JSON.stringify(a.sensor));
    return out;
  });
}
