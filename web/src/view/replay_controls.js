// The replay's controls, sent as commands on the replay socket: a timeline indexed by
// mission time (seek {time} while dragging, throttled), play/pause, reverse, speed
// (0.25x..16x), jump to a tick, and step one stored tick back or forward.
import { el } from '../dom.js';

const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16];
const THROTTLE_MS = 120;

export function createReplayControls(container, { send, neighbour, dt = 1 }) {
  let status = null;
  let shownT = null;
  let dragging = false;
  let lastSeek = 0;
  let seekTimer = null;
  // the tick last asked for by step(), until it is shown (keys pressed faster than the
  // server answers step from there)
  let wanted = null;
  let wantedTimer = null;

  const play = el('button', { type: 'button', class: 'primary', 'data-action': 'play', title: 'Play / pause (space)', 'aria-pressed': 'false' }, 'Play');
  const back = el('button', { type: 'button', 'data-action': 'step-back', title: 'Previous tick (←)' }, '◀︎ Tick');
  const fwd = el('button', { type: 'button', 'data-action': 'step-forward', title: 'Next tick (→)' }, 'Tick ▶︎');
  const reverse = el('button', { type: 'button', 'data-action': 'reverse', title: 'Play backwards', 'aria-pressed': 'false' }, 'Reverse');
  const speed = el('select', { 'data-testid': 'replay-speed', title: 'Times mission time' },
    SPEEDS.map((s) => el('option', { value: String(s) }, `${s}×`)));
  speed.value = '1';
  const scrub = el('input', { type: 'range', min: '0', max: '0', step: String(dt), value: '0', 'data-testid': 'scrubber', 'aria-label': 'Mission time' });
  const label = el('span', { class: 'scrub-label', 'data-testid': 'scrub-label' }, '–');
  const jump = el('input', { type: 'number', min: '0', step: '1', placeholder: 'tick', 'data-testid': 'jump-tick', 'aria-label': 'Jump to tick', title: 'Jump to tick (Enter)' });

  container.append(el('div', { class: 'controls replay-controls', role: 'toolbar', 'aria-label': 'Replay' },
    back, play, fwd, reverse, el('label', { class: 'speed' }, 'Speed ', speed),
    el('label', { class: 'jump' }, 'Tick ', jump)),
  el('div', { class: 'timeline' }, scrub, label));

  const seekTime = (time) => send({ type: 'seek', time: Math.max(0, time) });
  const flushSeek = () => {
    clearTimeout(seekTimer);
    seekTimer = null;
    lastSeek = performance.now();
    seekTime(Number(scrub.value));
  };
  scrub.addEventListener('pointerdown', () => { dragging = true; });
  const endDrag = () => { dragging = false; };
  scrub.addEventListener('pointerup', endDrag);
  scrub.addEventListener('pointercancel', endDrag);
  scrub.addEventListener('input', () => {
    setLabel(Number(scrub.value) / dt, Number(scrub.value));
    const wait = THROTTLE_MS - (performance.now() - lastSeek);
    if (wait <= 0) flushSeek();
    else if (!seekTimer) seekTimer = setTimeout(flushSeek, wait);
  });
  scrub.addEventListener('change', () => {
    dragging = false;
    flushSeek();
  });

  play.addEventListener('click', () => togglePlay());
  reverse.addEventListener('click', () => send({ type: 'direction', direction: status?.direction === 'reverse' ? 'forward' : 'reverse' }));
  speed.addEventListener('change', () => send({ type: 'speed', speed: Number(speed.value) }));
  jump.addEventListener('keydown', (e) => {
    if (e.key !== 'Enter') return;
    const n = Number(jump.value);
    if (jump.value !== '' && Number.isInteger(n) && n >= 0) send({ type: 'seek', tick: n });
  });
  back.addEventListener('click', () => step(-1));
  fwd.addEventListener('click', () => step(1));

  function togglePlay() {
    send({ type: status?.state === 'playing' ? 'pause' : 'resume' });
  }

  function step(dir) {
    const t = wanted ?? shownT ?? status?.t;
    if (t === null || t === undefined) return;
    const target = neighbour(t, dir) ?? t + dir;
    if (target < 0 || (Number.isFinite(status?.first) && target < status.first) || (Number.isFinite(status?.last) && target > status.last)) return;
    if (status?.state === 'playing') send({ type: 'pause' });
    send({ type: 'seek', tick: target });
    wanted = target;
    clearTimeout(wantedTimer);
    wantedTimer = setTimeout(() => { wanted = null; }, 1500);
  }

  function setLabel(t, time) {
    const last = status?.last;
    label.textContent = `${Number.isFinite(time) ? time.toFixed(dt < 1 ? 2 : 1) : '–'} s · t=${Number.isFinite(t) ? Math.round(t) : '–'}${Number.isFinite(last) ? ` / ${last}` : ''}`;
  }

  function render() {
    const s = status;
    const playing = s?.state === 'playing';
    play.textContent = playing ? 'Pause' : s?.state === 'ended' ? 'Play again' : 'Play';
    play.setAttribute('aria-pressed', String(playing));
    play.dataset.state = s?.state ?? '';
    reverse.setAttribute('aria-pressed', String(s?.direction === 'reverse'));
    reverse.classList.toggle('on', s?.direction === 'reverse');
    if (s && Number.isFinite(s.speed) && speed.value !== String(s.speed)) {
      if (![...speed.options].some((o) => o.value === String(s.speed))) speed.append(el('option', { value: String(s.speed) }, `${s.speed}×`));
      speed.value = String(s.speed);
    }
    if (s && Number.isFinite(s.first) && Number.isFinite(s.last)) {
      scrub.min = String(s.first * dt);
      scrub.max = String(s.last * dt);
      jump.min = String(s.first);
      jump.max = String(s.last);
    }
    if (!dragging && shownT !== null) {
      scrub.value = String(shownT * dt);
      setLabel(shownT, shownT * dt);
    }
  }

  return {
    update(s) {
      status = s;
      if (shownT === null && Number.isFinite(s.t)) shownT = s.t;
      render();
    },
    showTick(t) {
      shownT = t;
      if (t === wanted) wanted = null;
      if (status && Number.isFinite(status.last) && t > status.last) status = { ...status, last: t };
      render();
    },
    togglePlay,
    step,
    seekTime,
    destroy() {
      clearTimeout(seekTimer);
      clearTimeout(wantedTimer);
    },
  };
}
