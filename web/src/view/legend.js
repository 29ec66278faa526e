// The map's legend: what each mark means, with a checkbox per layer group
// (`data-layer="prior|particles|plan|agent|tracks|detections|truth|grid"`), and for a team
// one row per aircraft (its name and colour, `data-agent=NAME`) under the agent row. Open at
// tablet width and up; collapsed below it (a phone), where the open legend would cover most of the map.
import { el } from '../dom.js';
import { COLORS, RAMP_CSS, cssColor } from './colors.js';

// Below this width (CSS pixels) the legend starts collapsed: 768 is a tablet in portrait.
export const TABLET_MIN_WIDTH = 768;

const GROUPS = [
  { key: 'tracks', label: 'Tracks (2σ): GM ●, SMC ○', swatch: 'tracks' },
  { key: 'particles', label: 'Particles (colour per label)', swatch: 'particles' },
  { key: 'plan', label: 'Candidates by value, chosen plan', swatch: 'plan' },
  { key: 'agent', label: 'Agent, trail, sensor r_in / r_out', swatch: 'agent' },
  { key: 'detections', label: 'Detections', swatch: 'detections' },
  { key: 'truth', label: 'Ground truth ×', swatch: 'truth' },
  { key: 'prior', label: 'Prior clusters (2σ)', swatch: 'prior' },
  { key: 'grid', label: 'Grid', swatch: 'grid' },
  { key: 'basemap', label: 'Basemap', swatch: 'basemap' },
];

function swatch(kind) {
  const s = el('span', { class: `swatch swatch-${kind}`, 'aria-hidden': 'true' });
  if (kind === 'plan') s.style.background = RAMP_CSS;
  if (kind === 'agent') s.style.background = cssColor(COLORS.agent);
  if (kind === 'detections') s.style.background = cssColor(COLORS.detection);
  if (kind === 'prior') s.style.borderColor = cssColor(COLORS.prior, 0.6);
  return s;
}

export function createLegend(container, { visible, onToggle, onResize, hasTruth = true }) {
  const range = el('span', { class: 'legend-range muted' });
  const rows = GROUPS.map((g) => {
    const box = el('input', { type: 'checkbox', checked: visible[g.key] !== false, 'data-layer': g.key });
    box.addEventListener('change', () => onToggle(g.key, box.checked));
    const row = el('label', { class: 'legend-row', dataset: { group: g.key } }, box, swatch(g.swatch), el('span', {}, g.label));
    if (g.key === 'plan') row.append(range);
    return row;
  });
  // the team's aircraft, under the agent row (hidden without a team)
  const teamBox = el('div', { class: 'legend-team', 'data-testid': 'legend-team', hidden: true });
  rows.splice(rows.findIndex((r) => r.dataset.group === 'agent') + 1, 0, teamBox);
  let teamKey = '';
  const wide = typeof matchMedia !== 'function' || matchMedia(`(min-width: ${TABLET_MIN_WIDTH}px)`).matches;
  const noteText = el('span', {}, 'chosen plan and waypoints');
  const noteSwatch = el('span', { class: 'swatch swatch-best', 'aria-hidden': 'true' });
  const node = el('details', { class: 'map-legend', open: wide, 'data-testid': 'legend' }, el('summary', {}, 'Legend'), rows,
    el('div', { class: 'legend-row legend-note muted' }, noteSwatch, noteText));
  container.append(node);
  node.addEventListener('toggle', () => onResize?.());
  const api = {
    // The pixels the legend covers at the map's left edge.
    insets() {
      return { left: node.offsetLeft + node.offsetWidth + 8 };
    },
    // Shows the basemap row (with the tile set's name and attribution) or hides it.
    setBasemap(info) {
      const row = node.querySelector('[data-group=basemap]');
      if (!row) return;
      row.hidden = !info;
      if (info) row.lastChild.textContent = `Basemap: ${info.name}${info.attribution ? ` (${info.attribution})` : ''}`;
    },
    // Checks or unchecks a group's box (and tells onToggle).
    set(key, on) {
      const box = node.querySelector(`input[data-layer=${key}]`);
      if (!box || box.checked === on) return;
      box.checked = on;
      onToggle(key, on);
    },
    // team: [{name, color, silent?}] (a team of more than one) or null: one row per aircraft,
    // "silent" beside an aircraft the team's plan no longer counts on, "link lost" beside one
    // whose autopilot link is down (linkLost).
    setTeam(team) {
      const key = team ? team.map((a) => `${a.name}\u0000${a.color.join(',')}\u0000${a.silent ? 1 : 0}${a.linkLost ? 1 : 0}`).join('\u0001') : '';
      if (key === teamKey) return;
      teamKey = key;
      teamBox.hidden = !team;
      noteSwatch.style.display = team ? 'none' : '';
      noteText.textContent = team ? 'chosen plans and waypoints in each aircraft\u2019s colour' : 'chosen plan and waypoints';
      teamBox.replaceChildren(...(team ?? []).map((a) => el('div', {
        class: 'legend-row legend-agent', dataset: { agent: a.name, silent: a.silent ? 'true' : 'false' },
        title: a.silent ? 'no scan for a replanning interval: the team\u2019s plan does not count on it' : undefined,
      },
      el('span', { class: 'swatch swatch-agent', 'aria-hidden': 'true', style: { background: cssColor(a.color) } }),
      el('span', { class: 'legend-agent-name' }, a.name),
      ...(a.silent ? [el('span', { class: 'legend-agent-silent muted' }, ' silent')] : []),
      ...(a.linkLost ? [el('span', { class: 'legend-agent-link-lost', title: 'no HEARTBEAT from its autopilot: no plan is uploaded to it' }, ' link lost')] : []))));
    },
    setTruthAvailable(on) {
      const row = node.querySelector('[data-group=truth]');
      if (row) row.hidden = !on;
    },
    setRange(r) {
      range.textContent = r && Number.isFinite(r[0]) ? ` ${fmt(r[0])} … ${fmt(r[1])}` : '';
    },
    destroy() {
      node.remove();
    },
  };
  api.setTruthAvailable(hasTruth);
  api.setBasemap(null);
  return api;
}

function fmt(v) {
  const a = Math.abs(v);
  return a >= 1000 || (a < 0.01 && a > 0) ? v.toExponential(1) : v.toFixed(a >= 10 ? 0 : 2);
}
