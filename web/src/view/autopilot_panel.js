// The live mission's autopilots (GET /missions/ID/autopilot, polled every second): per
// aircraft its MAVLink link and the link's state (up, lost, waiting for the vehicle, none),
// the vehicle (autopilot, flight mode, armed), the last upload of the plan (which plan, how
// many waypoints, accepted or the vehicle's error), the link's URL (changed at run time), and
// the operator's switch "Autopilot follows the plan" (PUT .../autopilot/NAME {"follow"}).
// The server never arms, takes off or changes the mode: the switch only lets the bridge upload
// the plan in force. onBoard(board) gets every answer (the map's "link lost" notice).
import { el } from '../dom.js';
import { get, put } from '../api.js';

const POLL_MS = 1000;

const STATE_TEXT = { up: 'link up', lost: 'link lost', waiting: 'waiting for the vehicle', none: 'no link' };

export function createAutopilotPanel(container, { id, onError, onBoard }) {
  const path = `/missions/${encodeURIComponent(id)}/autopilot`;
  const list = el('div', { class: 'autopilot-list' });
  const panel = el('section', { class: 'panel panel-autopilot', 'data-testid': 'autopilot-panel', hidden: true },
    el('h3', {}, 'Autopilots'), list);
  container.prepend(panel);
  let timer = 0;
  let alive = true;
  let active = false;
  let editing = null; // the aircraft whose link field has the focus

  async function poll() {
    timer = 0;
    if (!alive || !active) return;
    try {
      const board = await get(path);
      if (!alive) return;
      render(board);
      onBoard?.(board);
    } catch {
      // the next poll tries again
    }
    if (alive && active) timer = setTimeout(poll, POLL_MS);
  }

  async function change(agent, body) {
    try {
      await put(`${path}/${encodeURIComponent(agent)}`, body);
    } catch (e) {
      onError(e);
    }
    clearTimeout(timer);
    poll();
  }

  function upload(u) {
    if (!u) return el('span', { class: 'muted', 'data-testid': 'autopilot-upload', dataset: { state: 'none' } }, 'no upload yet');
    const text = u.state === 'sending' ? `sending the plan of t=${u.planned_at}…`
      : u.state === 'accepted' ? `plan of t=${u.planned_at} accepted (${u.items} waypoints${u.resent ? `, ${u.resent} resent` : ''})`
        : `plan of t=${u.planned_at} refused: ${u.error}`;
    return el('span', { class: `autopilot-upload is-${u.state}`, 'data-testid': 'autopilot-upload', dataset: { state: u.state, plannedAt: String(u.planned_at) } }, text);
  }

  function render(board) {
    if (editing !== null) return; // not redrawn under the operator's typing
    const rows = board.aircraft.map((a) => {
      const v = a.bridge?.vehicle;
      const follow = el('input', { type: 'checkbox', 'data-testid': 'autopilot-follow', checked: a.follow, disabled: !a.link });
      follow.addEventListener('change', () => change(a.agent, { follow: follow.checked }));
      const field = el('input', { type: 'text', class: 'autopilot-link-field', 'data-testid': 'autopilot-link-field', value: a.link ?? '',
        placeholder: 'udpin://0.0.0.0:14550', spellcheck: false, 'aria-label': `${a.agent}'s MAVLink link` });
      field.addEventListener('focus', () => { editing = a.agent; });
      field.addEventListener('blur', () => { if (editing === a.agent) editing = null; });
      const set = el('button', { type: 'button', 'data-testid': 'autopilot-link-set' }, 'Set link');
      set.addEventListener('click', () => change(a.agent, { link: field.value.trim() === '' ? null : field.value.trim() }));
      const row = el('div', { class: 'autopilot-row', dataset: { agent: a.agent, state: a.state }, 'data-testid': 'autopilot-row' },
        el('div', { class: 'autopilot-head' },
          el('strong', {}, a.agent), ' ',
          el('span', { class: `autopilot-state is-${a.state}`, 'data-testid': 'autopilot-state', title: a.since ? `since ${a.since}` : undefined },
            STATE_TEXT[a.state] ?? a.state)),
        v ? el('div', { class: 'autopilot-vehicle', 'data-testid': 'autopilot-vehicle' },
          `${v.autopilot} · ${v.mode} · ${v.armed ? 'armed' : 'disarmed'}`,
          v.mission_mode ? null : el('span', { class: 'autopilot-warn' }, ' · not in mission mode: it does not fly the plan')) : null,
        a.link ? el('div', {}, upload(a.bridge?.upload)) : null,
        a.plan_error ? el('div', { class: 'autopilot-warn' }, a.plan_error) : null,
        a.bridge?.error ? el('div', { class: 'autopilot-warn' }, a.bridge.error) : null,
        el('label', { class: 'autopilot-follow' }, follow, ' Autopilot follows the plan'),
        el('div', { class: 'autopilot-link' }, field, set));
      return row;
    });
    list.replaceChildren(...rows);
  }

  return {
    // Polls while the mission is live and not ended; hidden otherwise.
    update(mission) {
      const on = mission?.source === 'live' && !['finished', 'stopped', 'failed', 'deleted'].includes(mission.state);
      panel.hidden = mission?.source !== 'live';
      if (on && !active) {
        active = true;
        poll();
      } else if (!on) {
        active = false;
        clearTimeout(timer);
      }
    },
    destroy() {
      alive = false;
      clearTimeout(timer);
      panel.remove();
    },
  };
}
