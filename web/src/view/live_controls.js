// The live mission's controls: Start, Pause, Step, Resume, Stop (POST /missions/ID/<action>;
// which are enabled follows the mission's state and source) and the pace in ticks/s, sent
// with start and resume (a running mission is paused and resumed at the new pace).
import { el } from '../dom.js';
import { post } from '../api.js';
import { confirmDialog } from './confirm.js';

const SPEEDS = [1, 2, 5, 10, 20, 50, 0];
const ACTIONS = [
  ['start', 'Start', 'Start the mission'],
  ['pause', 'Pause', 'Pause (space)'],
  ['step', 'Step', 'Run one tick'],
  ['resume', 'Resume', 'Resume (space)'],
  ['stop', 'Stop', 'Stop the mission for good'],
];

export function enabledActions(state, source) {
  const sim = source !== 'live';
  return {
    start: state === 'draft',
    pause: state === 'running',
    step: sim && (state === 'draft' || state === 'paused' || state === 'interrupted'),
    resume: state === 'paused' || state === 'interrupted',
    stop: state === 'draft' || state === 'running' || state === 'paused' || state === 'interrupted',
  };
}

export function createLiveControls(container, { id, onError, onMission }) {
  const path = (a) => `/missions/${encodeURIComponent(id)}/${a}`;
  let mission = null;
  let busy = false;
  const buttons = {};
  for (const [action, label, title] of ACTIONS) {
    buttons[action] = el('button', { type: 'button', 'data-action': action, title, class: action === 'stop' ? 'danger' : action === 'start' ? 'primary' : null, disabled: true }, label);
    buttons[action].addEventListener('click', () => run(action));
  }
  const speed = el('select', { 'data-testid': 'speed', title: 'Ticks per second' },
    SPEEDS.map((s) => el('option', { value: String(s) }, s === 0 ? 'max' : `${s}/s`)));
  speed.addEventListener('change', () => changeSpeed());
  container.append(el('div', { class: 'controls live-controls', role: 'toolbar', 'aria-label': 'Mission control' },
    Object.values(buttons), el('label', { class: 'speed' }, 'Speed ', speed)));

  const speedBody = () => ({ speed: Number(speed.value) });

  async function run(action) {
    if (busy || buttons[action].disabled) return;
    if (action === 'stop' && !(await confirmDialog('Stop the mission?', 'A stopped mission cannot be resumed; its ticks stay stored for replay.', 'Stop'))) return;
    busy = true;
    refresh();
    try {
      const body = action === 'start' || action === 'resume' ? speedBody() : {};
      const res = await post(path(action), body);
      const m = res?.mission ?? res;
      if (m?.state) onMission(m, res?.tick ?? null);
    } catch (e) {
      onError(e);
    } finally {
      busy = false;
      refresh();
    }
  }

  async function changeSpeed() {
    if (mission?.state !== 'running' || busy) return;
    busy = true;
    refresh();
    try {
      await post(path('pause'), {});
      const m = await post(path('resume'), speedBody());
      if (m?.state) onMission(m, null);
    } catch (e) {
      onError(e);
    } finally {
      busy = false;
      refresh();
    }
  }

  function refresh() {
    const en = enabledActions(mission?.state, mission?.source);
    for (const [a, b] of Object.entries(buttons)) {
      b.disabled = busy || !mission || !en[a];
      b.hidden = a === 'start' ? mission?.state !== 'draft' : a === 'resume' ? mission?.state === 'draft' : false;
    }
  }

  return {
    update(m) {
      const first = !mission;
      mission = { ...(mission ?? {}), ...m };
      if (first && Number.isFinite(m.speed)) {
        const v = String(m.speed);
        if (![...speed.options].some((o) => o.value === v)) speed.append(el('option', { value: v }, `${v}/s`));
        speed.value = v;
      }
      refresh();
    },
    // Space: pause a running mission, resume a paused one.
    toggle() {
      if (mission?.state === 'running') run('pause');
      else if (mission?.state === 'paused' || mission?.state === 'interrupted') run('resume');
    },
  };
}
