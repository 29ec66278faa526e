// The mission view, live (#/missions/ID: the stream, mission control) or replay
// (#/missions/ID/replay[?t=N]: the stored ticks again, with a timeline). Both draw the same
// map (deck.gl, orthographic, metres) and side panels; what differs is the socket and the
// controls. Layers are rebuilt once per animation frame at most, and only after a message.
import { el } from '../dom.js';
import { get } from '../api.js';
import { openSocket } from '../socket.js';
import { createMap } from '../view/map.js';
import { createLegend } from '../view/legend.js';
import { loadDefinition, normalise } from '../view/definition.js';
import { MissionHistory, loadTicks, loadTracksCsv } from '../view/history.js';
import { particleData } from '../view/particles.js';
import { priorShapes, sceneLayers, trackData } from '../view/layers.js';
import { createLineChart } from '../view/line_chart.js';
import { createBarChart } from '../view/bar_chart.js';
import { createTrackList } from '../view/track_list.js';
import { createAreaTable } from '../view/area_table.js';
import { createLiveControls } from '../view/live_controls.js';
import { createReplayControls } from '../view/replay_controls.js';
import { createPlanDownload } from '../view/plan_download.js';
import { createAutopilotPanel } from '../view/autopilot_panel.js';
import { pickBasemap } from '../view/basemap.js';
import { agentColor, cssColor, labelColor } from '../view/colors.js';
import '../view/view.css';

const PARTICLES = 256;
const PANEL_MS = 200;
const ENDED = new Set(['finished', 'stopped', 'failed']);

export function mountMissionView(root, { id, mode, query = {} }) {
  const replay = mode === 'replay';
  const enc = encodeURIComponent(id);
  let alive = true;
  let mission = null;
  let def = normalise(null);
  const history = new MissionHistory();
  let tick = null; // the tick shown
  let lastTick = null; // the last tick message
  let replayStatus = null;
  let frame = null; // the particle frame shown
  let pdata = particleData(null);
  let hovered = null; // {label, from: 'map'|'list'}
  let visible = { prior: true, particles: true, plan: true, agent: true, tracks: true, detections: true, truth: true, grid: true };
  let deleted = false;
  const cleanups = [];

  // ---- DOM
  const badge = el('span', { class: 'state-badge', 'data-testid': 'mission-state' }, '…');
  const title = el('h2', { class: 'mv-title' }, el('span', { class: 'mv-name' }, id), badge);
  const tickBox = el('span', { class: 'mv-tick', 'data-testid': 'tick', 'aria-live': 'off' }, 't = –');
  const hypBox = el('span', { class: 'mv-hyp muted', 'data-testid': 'hypotheses' });
  const controlsBox = el('div', { class: 'mv-controls' });
  const links = el('div', { class: 'mv-links' });
  const banner = el('div', { class: 'error-banner', role: 'alert', 'data-testid': 'error-banner', hidden: true });
  const header = el('div', { class: 'mv-header' }, el('a', { href: '#/missions', class: 'mv-back', title: 'All missions' }, '← Missions'),
    title, el('div', { class: 'mv-counter' }, tickBox, hypBox), controlsBox, links);
  const mapBox = el('div', { class: 'mv-map', 'data-testid': 'map' });
  const tooltip = el('div', { class: 'map-tooltip', 'data-testid': 'track-tooltip', hidden: true });
  // "link lost" over the map while an autopilot's link is down (live missions)
  const linkNotice = el('div', { class: 'map-link-notice', role: 'status', 'data-testid': 'map-link-lost', hidden: true });
  const timelineBox = el('div', { class: 'mv-timeline' });
  const mapCol = el('div', { class: 'mv-mapcol' }, mapBox, replay ? timelineBox : null);
  const cardCanvas = el('canvas', { class: 'chart chart-bars', 'aria-label': 'Cardinality distribution' });
  const entCanvas = el('canvas', { class: 'chart chart-line', 'aria-label': 'Entropy over time' });
  const ospaCanvas = el('canvas', { class: 'chart chart-line', 'aria-label': 'OSPA(2) over time' });
  const pallCanvas = el('canvas', { class: 'chart chart-line', 'aria-label': 'P(all found) over time' });
  const pallInfo = el('span', { class: 'muted' });
  const areasPanel = el('section', { class: 'panel panel-areas', 'data-testid': 'areas-panel' }, el('h3', {}, 'Search areas'));
  const cardInfo = el('span', { class: 'muted' });
  const entInfo = el('span', { class: 'muted' });
  const ospaInfo = el('span', { class: 'muted' });
  const ospaPanel = el('section', { class: 'panel', 'data-testid': 'ospa-panel' }, el('h3', {}, 'OSPA(2) over time (s) ', ospaInfo), ospaCanvas);
  const tracksPanel = el('section', { class: 'panel panel-tracks' });
  const side = el('aside', { class: 'mv-side' },
    areasPanel,
    el('section', { class: 'panel', 'data-testid': 'p-all-found-panel' }, el('h3', {}, 'P(all found) over time (s) ', pallInfo), pallCanvas),
    el('section', { class: 'panel', 'data-testid': 'cardinality-panel' }, el('h3', {}, 'Cardinality ', cardInfo), cardCanvas),
    el('section', { class: 'panel', 'data-testid': 'entropy-panel' }, el('h3', {}, 'Entropy over time (s) ', entInfo), entCanvas),
    ospaPanel, tracksPanel);
  const view = el('div', { class: `mission-view ${replay ? 'is-replay' : 'is-live'}` }, header, banner, el('div', { class: 'mv-body' }, mapCol, side));
  root.append(view);
  mapBox.append(tooltip, linkNotice);
  // a click on the map leaves a text field, so that the keys drive the view again
  mapBox.addEventListener('pointerdown', () => {
    const a = document.activeElement;
    if (a instanceof HTMLElement && a.matches('input, select, textarea')) a.blur();
  });

  function showError(e) {
    const msg = e?.status ? `${e.status}: ${e.message}` : String(e?.message ?? e);
    banner.replaceChildren(el('span', {}, msg), el('button', { type: 'button', class: 'banner-close', 'aria-label': 'Dismiss', onclick: () => { banner.hidden = true; } }, '×'));
    banner.hidden = false;
  }

  // ---- map, legend, charts, track list
  let legend = null;
  const map = createMap(mapBox, {
    onHover: onMapHover,
    onZoom: () => schedule(),
    onError: (e) => showError(new Error(`map: ${e?.message ?? e}`)),
    keyboard: !replay,
    insets: () => legend?.insets() ?? {},
  });
  cleanups.push(() => map.destroy());
  legend = createLegend(mapBox, {
    visible,
    onResize: () => map.refit(),
    onToggle: (key, on) => {
      visible = { ...visible, [key]: on };
      if (key === 'grid') map.setGridVisible(on);
      if (key === 'basemap') map.setBasemapVisible(on);
      schedule();
    },
  });
  const cardChart = createBarChart(cardCanvas, { color: '#1f6feb' });
  const pick = replay ? (time) => replayControls?.seekTime(time) : null;
  const entChart = createLineChart(entCanvas, { color: '#1f6feb', onPick: pick });
  const ospaChart = createLineChart(ospaCanvas, { color: '#2e7d32', onPick: pick });
  const pallChart = createLineChart(pallCanvas, { color: '#8a3ffc', onPick: pick });
  cleanups.push(() => entChart.destroy(), () => ospaChart.destroy(), () => pallChart.destroy());
  const areaTable = createAreaTable(areasPanel);
  const trackList = createTrackList(tracksPanel, { onHover: (label) => setHover(label ? { label, from: 'list' } : null) });
  const sideResize = new ResizeObserver(() => {
    cardChart.redraw();
    entChart.redraw();
    ospaChart.redraw();
    pallChart.redraw();
  });
  sideResize.observe(side);
  cleanups.push(() => sideResize.disconnect());

  // ---- controls
  let liveControls = null;
  let replayControls = null;
  let planDownload = null;
  let autopilot = null;
  let linkLost = new Set(); // aircraft whose autopilot link is lost
  if (replay) {
    // the timeline is made once the definition (its step length dt) is known
    cleanups.push(() => replayControls?.destroy());
    links.append(el('a', { href: `#/missions/${enc}`, 'data-testid': 'live-link', class: 'button-link' }, 'Live view'));
  } else {
    liveControls = createLiveControls(controlsBox, {
      id,
      onError: showError,
      onMission: (m, t) => {
        setMission(m);
        if (t) onTick(t);
      },
    });
    planDownload = createPlanDownload(links, { id, onError: showError });
    autopilot = createAutopilotPanel(side, {
      id,
      onError: showError,
      onBoard: (board) => {
        const lost = board.aircraft.filter((a) => a.state === 'lost').map((a) => a.agent);
        linkNotice.hidden = lost.length === 0;
        linkNotice.textContent = lost.length ? `${lost.join(', ')}: autopilot link lost, no plan uploaded` : '';
        const key = lost.join('\u0000');
        if (key !== [...linkLost].join('\u0000')) {
          linkLost = new Set(lost);
          schedule();
        }
      },
    });
    cleanups.push(() => autopilot.destroy());
    links.append(
      el('a', { href: `#/missions/${enc}/replay`, 'data-testid': 'replay-link', class: 'button-link' }, 'Replay'),
    );
  }

  function setMission(m) {
    mission = { ...(mission ?? {}), ...m };
    badge.textContent = mission.state;
    badge.dataset.state = mission.state;
    title.querySelector('.mv-name').textContent = mission.name ?? id;
    liveControls?.update(mission);
    autopilot?.update(mission);
    view.classList.toggle('has-ended', ENDED.has(mission.state));
    ospaPanel.hidden = mission.source === 'live';
    legend.setTruthAvailable(mission.source !== 'live');
    if (!replay) {
      const link = links.querySelector('[data-testid=replay-link]');
      link.classList.toggle('primary', ENDED.has(mission.state));
      if (ENDED.has(mission.state)) link.dataset.action = 'replay';
      else delete link.dataset.action;
    }
    schedule({ charts: true });
  }

  // ---- data in
  function onTick(msg) {
    lastTick = msg;
    const prev = history.last;
    if (!replay && mission?.source === 'simulated' && prev !== null && msg.t > prev + 1) fillGap(prev + 1, msg.t - 1);
    history.addTick(msg);
    if (replay || !tick || msg.t >= tick.t) {
      tick = msg;
      replayControls?.showTick(msg.t);
      showCounter();
      refreshTooltip();
    }
    schedule({ charts: true });
  }

  function onParticles(msg) {
    if (!replay && tick && msg.t < tick.t) return; // a late frame of an older tick
    frame = msg;
    pdata = particleData(msg, map.projection);
    schedule();
  }

  function onMessage(msg) {
    if (!alive) return;
    switch (msg.type) {
      case 'hello':
        if (msg.mission) setMission(msg.mission);
        break;
      case 'tick':
        onTick(msg);
        break;
      case 'particles':
        onParticles(msg);
        break;
      case 'state':
        if (msg.state === 'deleted') {
          deleted = true;
          setMission({ state: 'deleted' });
          showError(new Error(`the mission was deleted${msg.reason ? ` (${msg.reason})` : ''}`));
        } else {
          setMission({ state: msg.state, ...(msg.error ? { error: msg.error } : {}) });
          if (msg.state === 'failed' && msg.error) showError(new Error(`mission failed: ${msg.error}`));
        }
        break;
      case 'replay':
        replayStatus = msg;
        replayControls?.update(msg);
        break;
      case 'error':
        showError(new Error(msg.field ? `${msg.field}: ${msg.detail}` : msg.detail));
        break;
      default:
        break;
    }
  }

  // A slow client's stream drops ticks (it coalesces to the latest): read the missing ones
  // from the database, a range at a time, for the trail and the charts.
  let gap = null;
  let gapTimer = null;
  function fillGap(from, to) {
    gap = gap ? [Math.min(gap[0], from), Math.max(gap[1], to)] : [from, to];
    if (gapTimer) return;
    gapTimer = setTimeout(async () => {
      const [a, b] = gap;
      gap = null;
      try {
        let next = a;
        while (next !== null && next <= b && alive) {
          const page = await get(`/missions/${enc}/ticks`, { from: next, to: b, limit: 250 });
          for (const t of page.ticks ?? []) history.addTick(t);
          next = page.next;
        }
        schedule({ charts: true });
      } catch {
        // the next gap tries again
      } finally {
        gapTimer = null;
        if (gap && alive) fillGap(gap[0], gap[1]);
      }
    }, 400);
  }
  cleanups.push(() => clearTimeout(gapTimer));

  // ---- hover
  function onMapHover(info) {
    const track = info.object?.track;
    if (track) {
      setHover({ label: track.label, from: 'map' }, { ...info, object: track });
      return true;
    }
    if (hovered?.from === 'map') setHover(null);
    return false;
  }

  function setHover(h, info) {
    const changed = (h?.label ?? null) !== (hovered?.label ?? null);
    hovered = h;
    if (h && info && info.object) {
      tipAt = [info.x, info.y];
      fillTooltip(info.object);
    } else if (!h || h.from !== 'map') {
      tooltip.hidden = true;
    }
    if (changed) {
      trackList.highlight(h?.label ?? null);
      schedule();
    }
  }

  // The tooltip of a track (label, kind, r, mean) next to the pointer, inside the map.
  let tipAt = [0, 0];
  function fillTooltip(o) {
    tooltip.replaceChildren(
      el('strong', { style: { color: cssColor(labelColor(o.label)) } }, o.label),
      el('span', {}, ` ${o.kind} · r=${o.r.toFixed(3)}`),
      el('div', { class: 'muted' }, `mean ${o.mean[0].toFixed(1)}, ${o.mean[1].toFixed(1)} m`));
    tooltip.dataset.label = o.label;
    tooltip.hidden = false;
    const [x, y] = tipAt;
    const w = tooltip.offsetWidth;
    const h = tooltip.offsetHeight;
    tooltip.style.left = `${x + 14 + w > mapBox.clientWidth ? Math.max(0, x - 14 - w) : x + 14}px`;
    tooltip.style.top = `${y + 14 + h > mapBox.clientHeight ? Math.max(0, y - 14 - h) : y + 14}px`;
  }

  // A new tick under a hovered track: its numbers now, or no tooltip if it is gone.
  function refreshTooltip() {
    if (hovered?.from !== 'map' || tooltip.hidden) return;
    const e = tick?.estimates?.find((x) => x.label === hovered.label);
    if (e) fillTooltip(e);
    else tooltip.hidden = true;
  }

  // ---- drawing (at most once per animation frame)
  let pending = 0;
  let chartsDirty = true;
  let shapes = [];
  let drawn = { particles: 0, particleLabels: 0, tracks: 0, candidates: 0, truth: 0, trail: 0, agents: 0 };
  let drawnTeam = null; // the team as last drawn (a team of more than one), or null
  // At the next animation frame, or after 100 ms if frames are slow to come (a busy GPU).
  let fallback = 0;
  function schedule({ charts = false } = {}) {
    chartsDirty = chartsDirty || charts;
    if (pending || !alive) return;
    pending = requestAnimationFrame(flush);
    fallback = setTimeout(flush, 100);
  }

  function flush() {
    cancelAnimationFrame(pending);
    clearTimeout(fallback);
    pending = 0;
    if (!alive) return;
    const t = tick?.t ?? -1;
    const trail = tick ? history.trail(t) : [];
    // before the first tick: the agent at its start (unless it starts at random)
    const start = def.agentStart && !def.raw?.random_start ? { x: def.agentStart[0], y: def.agentStart[1] } : null;
    const agent = tick?.agent ?? start;
    const hoverPath = hovered ? history.trackPath(hovered.label, t) : [];
    const team = teamScene(t);
    const scene = sceneLayers({
      shapes,
      tick,
      agent,
      trail,
      sensor: def.sensor,
      tracks: trackData(tick?.estimates, map.pxPerM),
      particles: pdata,
      hovered: hovered?.label ?? null,
      historyPath: hoverPath,
      visible,
      showTruth: visible.truth && mission?.source !== 'live',
      pxPerM: map.pxPerM,
      projection: map.projection,
      team,
    });
    drawnTeam = team;
    legend.setTeam(team);
    legend.setRange(scene.range);
    map.setLayers(scene.layers);
    drawn = scene.counts;
    if (chartsDirty) panels();
  }

  // A team of more than one (the definition's, or the tick's "agents"), each aircraft in its
  // colour at its tick position (before the first tick: its start), with its trail, its
  // sensor's radii and its plan, and whether it is silent (the team's plan no longer counts on
  // it: no scan of it for a replanning interval); null for one agent.
  function teamScene(t) {
    const ticked = tick?.agents ?? [];
    const n = Math.max(def.team?.length ?? 0, ticked.length);
    if (n < 2) return null;
    const out = [];
    for (let i = 0; i < n; ++i) {
      const d = def.team?.[i];
      const a = ticked[i];
      const start = d?.start && !def.raw?.random_start ? d.start : null;
      out.push({
        name: a?.name ?? d?.name ?? `uav${i + 1}`,
        color: agentColor(i),
        at: a?.agent ? [a.agent.x, a.agent.y] : tick ? null : start,
        trail: tick ? history.teamTrail(i, t) : [],
        sensor: d?.sensor ?? def.sensor,
        plan: a?.plan ?? null,
        silent: a?.silent === true,
        linkLost: linkLost.has(a?.name ?? d?.name),
      });
    }
    return out;
  }

  function showCounter() {
    const dt = def.dt;
    const t = tick?.t ?? null;
    tickBox.textContent = t === null ? 't = –' : `t = ${t} · ${(t * dt).toFixed(dt < 1 ? 2 : 1)} s`;
    tickBox.dataset.t = t === null ? '' : String(t);
    hypBox.textContent = tick ? `${tick.hypotheses} hypotheses` : '';
  }

  // The side panels at most every PANEL_MS (charts and the track list cost a repaint each;
  // the tick counter is immediate), and once more after the last change.
  let panelAt = 0;
  let panelTimer = 0;
  function panels() {
    const wait = PANEL_MS - (performance.now() - panelAt);
    if (wait <= 0) drawPanels();
    else if (!panelTimer) panelTimer = setTimeout(() => { panelTimer = 0; if (alive) drawPanels(); }, wait);
  }

  function drawPanels() {
    chartsDirty = false;
    panelAt = performance.now();
    clearTimeout(panelTimer);
    panelTimer = 0;
    const dt = def.dt;
    const t = tick?.t ?? null;
    showCounter();
    const card = trimPmf(tick?.cardinality ?? []);
    cardChart.set(card);
    cardInfo.textContent = card.length ? `E[n] = ${mean(tick.cardinality).toFixed(2)}` : '';
    const last = history.last ?? 0;
    const xMax = Math.max(((mission?.duration ?? 1) - 1) * dt, last * dt, dt);
    const xMin = 0;
    const toTime = (xs) => xs.map((x) => x * dt);
    const ent = history.series('entropy');
    entChart.set({ xs: toTime(ent.xs), ys: ent.ys, xMin, xMax, mark: t === null ? null : t * dt });
    entInfo.textContent = tick && Number.isFinite(tick.entropy) ? `now ${tick.entropy.toFixed(2)}` : '';
    if (!ospaPanel.hidden) {
      const o = history.series('ospa2');
      ospaChart.set({ xs: toTime(o.xs), ys: o.ys, xMin, xMax, mark: t === null ? null : t * dt });
      ospaInfo.textContent = tick && Number.isFinite(tick.ospa2) ? `now ${tick.ospa2.toFixed(2)} m` : '';
    }
    const pall = history.series('p_all_found');
    pallChart.set({ xs: toTime(pall.xs), ys: pall.ys, xMin, xMax, mark: t === null ? null : t * dt });
    pallInfo.textContent = tick?.mission ? `now ${(100 * tick.mission.p_all_found).toFixed(1)}%` : '';
    areaTable.set(tick?.areas ?? [], tick?.mission ?? null, tick?.plan ?? null);
    trackList.set(tick?.estimates ?? [], hovered?.label ?? null);
  }

  // ---- sockets
  let socket = null;
  let opened = 0;
  function connect() {
    const n = Math.max(0, Math.min(100000, Number.parseInt(query.particles ?? PARTICLES, 10) || 0));
    let path;
    if (replay) {
      path = `/missions/${enc}/replay?particles=${n}`;
      if (query.t !== undefined && /^\d+$/.test(String(query.t))) path += `&from=${query.t}`;
    } else {
      path = `/missions/${enc}/stream?particles=${n}`;
    }
    socket = openSocket(path, {
      onOpen: () => {
        // after a reconnection, fill the gap in the history from the database
        if (++opened > 1 && !replay) loadTicks(id, history, { from: (history.last ?? -1) + 1, alive: () => alive }).then(() => schedule({ charts: true })).catch(() => {});
      },
      onMessage,
      final: () => deleted || !alive,
    });
  }

  // ---- start
  (async () => {
    try {
      const m = await get(`/missions/${enc}`);
      if (!alive) return;
      setMission(m);
      def = await loadDefinition(id, m);
      if (!alive) return;
      planDownload?.setOrigin(def.origin);
      planDownload?.setTeam(def.team?.map((a) => a.name) ?? null);
      if (def.origin) {
        // the basemap under everything, in place of the metric grid (the legend switches them)
        const info = await pickBasemap(get, def.origin);
        if (!alive) return;
        map.setGeo(def.origin, info);
        pdata = particleData(frame, map.projection); // a frame that came first, in the new plane
        legend.setBasemap(info);
        if (info) legend.set('grid', false);
        view.dataset.basemap = info?.id ?? '';
      }
      shapes = priorShapes(def.clusters);
      map.setWorkspace(def.workspace);
      schedule({ charts: true });
    } catch (e) {
      if (alive) showError(e);
      return;
    }
    if (replay) {
      replayControls = createReplayControls(timelineBox, {
        send: (cmd) => socket?.send(cmd),
        neighbour: (t, dir) => history.neighbour(t, dir),
        dt: def.dt,
      });
    }
    connect();
    // the history over time: ticks (and in replay the tracks' CSV) loaded once
    const jobs = [loadTicks(id, history, { estimates: !replay, alive: () => alive })];
    if (replay) jobs.push(loadTracksCsv(id, history));
    for (const job of jobs) {
      job.then(() => schedule({ charts: true })).catch((e) => {
        if (alive) showError(e);
      });
    }
  })();

  // ---- keyboard: space = play/pause; replay: Left/Right = previous/next tick
  const typing = (t) => t instanceof HTMLElement && (t.closest('input, select, textarea, [contenteditable=""], [contenteditable=true]') !== null);
  const onKey = (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey || typing(e.target) || document.querySelector('dialog[open]')) return;
    if (e.key === ' ' || e.code === 'Space') {
      e.preventDefault();
      if (e.repeat) return;
      if (replay) replayControls?.togglePlay();
      else liveControls?.toggle();
    } else if (replay && (e.key === 'ArrowLeft' || e.key === 'ArrowRight')) {
      e.preventDefault();
      replayControls?.step(e.key === 'ArrowLeft' ? -1 : 1);
    }
  };
  // a focused button would also "click" on the space key's release
  const onKeyUp = (e) => {
    if ((e.key === ' ' || e.code === 'Space') && e.target instanceof HTMLButtonElement && e.target.closest('.mission-view')) e.preventDefault();
  };
  document.addEventListener('keydown', onKey);
  document.addEventListener('keyup', onKeyUp);
  cleanups.push(() => {
    document.removeEventListener('keydown', onKey);
    document.removeEventListener('keyup', onKeyUp);
  });

  // ---- test hooks
  const hooks = {
    mode: replay ? 'replay' : 'live',
    get t() {
      return tick?.t ?? null;
    },
    get replay() {
      return replayStatus;
    },
    get lastTick() {
      return lastTick;
    },
    get deck() {
      return map.deck;
    },
    get mission() {
      return mission;
    },
    get frame() {
      return frame;
    },
    counts: () => ({ ...drawn }),
    // the team as drawn: [{name, color, at, trail (its length)}], or null for one agent
    team: () => drawnTeam?.map((a) => ({ name: a.name, color: a.color, at: a.at, trail: a.trail.length })) ?? null,
    // the base layer's segments: {grid, workspace, searchArea (the boundary's edges)}
    base: () => map.baseCounts(),
    workspace: () => def.workspace,
    toScreen: (p) => map.toScreen(p),
    latLonToScreen: (lat, lon) => map.latLonToScreen(lat, lon),
    toWorld: (p) => map.toWorld(p),
    plane: () => (map.projection.mercator ? 'mercator' : 'metric'),
    origin: () => def.origin,
    basemap: () => view.dataset.basemap || null,
    setVisible: (key, on) => legend.set(key, on),
  };
  window.__unisatView = hooks;

  return () => {
    alive = false;
    if (pending) cancelAnimationFrame(pending);
    clearTimeout(fallback);
    clearTimeout(panelTimer);
    socket?.close();
    for (const c of cleanups.reverse()) {
      try {
        c();
      } catch {
        // keep releasing the rest
      }
    }
    if (window.__unisatView === hooks) delete window.__unisatView;
  };
}

// The pmf up to where its tail is negligible (at least 6 bars).
function trimPmf(p) {
  let n = p.length;
  while (n > 6 && p[n - 1] < 1e-4) --n;
  return p.slice(0, n);
}

function mean(p) {
  let s = 0;
  for (let i = 0; i < p.length; ++i) s += i * p[i];
  return s;
}
