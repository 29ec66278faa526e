// "Download plan" in the live view: the plan in force as a file an autopilot's ground station
// loads, GET /missions/ID/plan?format=qgc (QGroundControl .plan) or wpl (QGC WPL 110, Mission
// Planner and ArduPilot), at the altitude given (metres above home; empty: the mission
// origin's alt). Shown only for a mission with a geodetic origin (the server answers 409
// without one); the server's refusal (no plan yet, a bad altitude) goes to onError. For a
// team, a choice of the aircraft whose plan it is (`&agent=NAME`, the file named after it).
import { el } from '../dom.js';
import { request } from '../api.js';

export function createPlanDownload(container, { id, onError }) {
  const format = el('select', { 'data-testid': 'plan-format', title: 'Plan file format' },
    el('option', { value: 'qgc' }, 'QGC .plan'), el('option', { value: 'wpl' }, 'WPL (Mission Planner)'));
  const alt = el('input', { type: 'number', min: '1', max: '10000', step: '1', size: 5, 'data-testid': 'plan-alt',
    placeholder: 'alt m', title: 'Flight altitude in metres above home (empty: the origin\u2019s alt)' });
  const button = el('button', { type: 'button', 'data-testid': 'download-plan', title: 'Download the plan in force for an autopilot' }, 'Download plan');
  const agent = el('select', { 'data-testid': 'plan-agent', title: 'The aircraft whose plan to download', hidden: true });
  const box = el('div', { class: 'controls plan-download', hidden: true }, button, agent, format, alt);
  container.append(box);

  button.addEventListener('click', async () => {
    const who = agent.hidden ? undefined : agent.value;
    const query = { format: format.value, alt: alt.value === '' ? undefined : alt.value, agent: who };
    button.disabled = true;
    try {
      const res = await request('GET', `/missions/${encodeURIComponent(id)}/plan`, undefined, { raw: true, query });
      const blob = await res.blob();
      const stem = who === undefined ? id : `${id}-${who.replace(/[^A-Za-z0-9._-]+/g, '_')}`;
      const name = format.value === 'qgc' ? `${stem}.plan` : `${stem}.waypoints`;
      const url = URL.createObjectURL(blob);
      const a = el('a', { href: url, download: name, hidden: true });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    } catch (e) {
      onError(e);
    } finally {
      button.disabled = false;
    }
  });

  return {
    // origin: the definition's {lat, lon, alt?} or null
    setOrigin(origin) {
      box.hidden = !origin;
      if (origin && alt.value === '' && Number(origin.alt) > 0) alt.value = String(origin.alt);
    },
    // names: the team's aircraft (more than one) or null (one agent: no choice, no agent=)
    setTeam(names) {
      const team = names?.length > 1 ? names : null;
      agent.hidden = !team;
      agent.replaceChildren(...(team ?? []).map((n) => el('option', { value: n }, n)));
    },
  };
}
