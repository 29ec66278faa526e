// The missions screen (#/missions): every mission (all pages of GET /missions), filtered by
// state, with open, replay, re-run, export and delete per row, and import of a bundle.
// While the page is visible and a mission is running, the list refreshes every 2 s. Above the
// list, the database's integrity check as /readyz reports it: its progress while it runs (every
// 5 s), and a warning that stays when it found the file corrupt.
import { el } from '../dom.js';
import { del, get, post, request } from '../api.js';
import './missions.css';

const STATES = ['draft', 'running', 'paused', 'finished', 'stopped', 'failed', 'interrupted'];
const REFRESH_MS = 2000;

function localTime(iso) {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString(undefined, { year: 'numeric', month: 'short', day: 'numeric', hour: '2-digit', minute: '2-digit', second: '2-digit' });
}

export function mountMissions(root, { query = {} } = {}) {
  let mounted = true;
  let timer = null;
  let loading = null;
  let again = false;
  let missions = [];
  let stateFilter = STATES.includes(query.state) ? query.state : '';
  const rows = new Map(); // id -> {tr, key}

  const banner = el('div', { class: 'error-banner', role: 'alert', 'data-testid': 'missions-error', hidden: true });
  const dbHealth = el('div', { 'data-testid': 'db-health', hidden: true });
  let healthTimer = null;
  const info = el('span', { class: 'muted count' });
  const notice = el('span', { class: 'notice', role: 'status', 'data-testid': 'missions-notice' });
  const filter = el('select', { 'aria-label': 'Filter by state', 'data-testid': 'state-filter' },
    el('option', { value: '' }, 'all states'), STATES.map((s) => el('option', { value: s }, s)));
  filter.value = stateFilter;
  const fileInput = el('input', { type: 'file', accept: '.json,application/json', hidden: true, 'data-testid': 'import-file' });
  const importBtn = el('button', { type: 'button', 'data-testid': 'import', title: 'Import a mission bundle (a file exported here or by GET /missions/ID/export)', onclick: () => fileInput.click() }, 'Import\u2026');
  const tbody = el('tbody');
  const empty = el('div', { class: 'missions-empty', 'data-testid': 'missions-empty', hidden: true });
  const table = el('table', { class: 'missions-table', 'data-testid': 'missions-table' },
    el('thead', {}, el('tr', {}, ['Name', 'State', 'Scenario', 'Planner', 'Source', 'Ticks / duration', 'Created', ''].map((h) => el('th', { scope: 'col' }, h)))),
    tbody);
  const dialog = el('dialog', { class: 'confirm-dialog', 'data-testid': 'confirm-dialog' });

  root.append(el('div', { class: 'missions-screen' },
    el('div', { class: 'missions-head' },
      el('h2', {}, 'Missions'), info, notice,
      el('span', { class: 'spacer' }),
      el('label', { class: 'muted' }, 'State ', filter),
      el('button', { type: 'button', 'data-testid': 'refresh', onclick: () => load() }, 'Refresh'),
      importBtn, fileInput,
      el('a', { class: 'button primary', href: '#/new' }, 'New mission')),
    dbHealth, banner, table, empty, dialog));

  // The integrity check of the database (/readyz, public): shown while it runs and when it
  // found a problem; nothing once it passed.
  async function checkHealth() {
    healthTimer = null;
    let ready = null;
    try {
      const res = await fetch('/readyz', { headers: { Accept: 'application/json' } });
      if (res.ok) ready = await res.json();
    } catch { /* the list's own error says the server is unreachable */ }
    if (!mounted) return;
    const check = ready?.db_check ?? {};
    dbHealth.dataset.state = check.state ?? 'unknown';
    if (check.state === 'corrupt') {
      dbHealth.className = 'error-banner';
      const n = check.problem_count ?? 0;
      dbHealth.textContent = `The database failed its integrity check (${check.mode} check, ${n} problem${n === 1 ? '' : 's'}`
        + `${check.problems?.length ? `; first: ${check.problems[0]}` : ''}). The server serves what it can read; `
        + 'keep a copy of the file and see the server log (unisat db check lists every problem).';
      dbHealth.hidden = false;
    } else if (check.state === 'checking') {
      dbHealth.className = 'muted';
      dbHealth.textContent = `Checking the database's integrity in the background: ${Math.round(100 * (check.progress ?? 0))}%`
        + ' (the missions are served meanwhile).';
      dbHealth.hidden = false;
      healthTimer = setTimeout(checkHealth, 5000);
    } else {
      dbHealth.hidden = true;
    }
  }

  function showError(text) {
    banner.textContent = text;
    banner.hidden = !text;
  }

  async function fetchAll() {
    const all = [];
    let cursor = null;
    for (let guard = 0; guard < 1000; ++guard) {
      const page = await get('/missions', { state: stateFilter || undefined, cursor: cursor ?? undefined, limit: 500 });
      all.push(...(page.missions ?? []));
      cursor = page.next;
      if (!cursor) break;
    }
    return all;
  }

  // Loads the list; a load asked for while one runs is done once it ends.
  async function load() {
    if (loading) {
      again = true;
      return loading;
    }
    loading = (async () => {
      try {
        const list = await fetchAll();
        if (!mounted) return;
        missions = list;
        render();
        if (!banner.dataset.sticky) showError('');
      } catch (e) {
        if (mounted) showError(`Could not load the missions: ${e.message}`);
      }
    })();
    await loading;
    loading = null;
    if (again && mounted) {
      again = false;
      await load();
    }
    schedule();
  }

  function schedule() {
    const running = missions.some((m) => m.state === 'running');
    if (running && !timer && mounted) {
      timer = setInterval(() => { if (document.visibilityState === 'visible') load(); }, REFRESH_MS);
    } else if (!running && timer) {
      clearInterval(timer);
      timer = null;
    }
  }

  function onVisibility() {
    if (document.visibilityState === 'visible' && timer) load();
  }
  document.addEventListener('visibilitychange', onVisibility);

  async function act(fn) {
    delete banner.dataset.sticky;
    notice.textContent = '';
    try {
      await fn();
    } catch (e) {
      if (!mounted) return;
      banner.dataset.sticky = '1';
      showError(e.message || String(e));
    }
  }

  async function rerun(m) {
    await act(async () => {
      const created = await post(`/missions/${m.id}/rerun`, {});
      if (mounted) location.hash = `#/missions/${created.id}`;
    });
  }

  async function exportMission(m) {
    await act(async () => {
      const res = await request('GET', `/missions/${m.id}/export`, undefined, { raw: true });
      const blob = await res.blob();
      const url = URL.createObjectURL(new Blob([blob], { type: 'application/json' }));
      const a = el('a', { href: url, download: `${m.id}.json`, hidden: true });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    });
  }

  function confirmDelete(m) {
    const ok = el('button', { type: 'button', class: 'danger', 'data-testid': 'confirm-ok', value: 'ok' }, 'Delete');
    const cancel = el('button', { type: 'button', 'data-testid': 'confirm-cancel', value: 'cancel' }, 'Cancel');
    dialog.replaceChildren(
      el('h3', {}, 'Delete mission?'),
      el('p', {}, 'Delete ', el('strong', { 'data-testid': 'confirm-name' }, m.name), ` (${m.id}) and all its ticks, scans and events? This cannot be undone.`),
      el('menu', {}, cancel, ok));
    cancel.addEventListener('click', () => dialog.close());
    ok.addEventListener('click', async () => {
      dialog.close();
      await act(async () => {
        await del(`/missions/${m.id}`);
      });
      load();
    });
    dialog.showModal();
    cancel.focus();
  }

  fileInput.addEventListener('change', async () => {
    const file = fileInput.files?.[0];
    fileInput.value = '';
    if (!file) return;
    importBtn.disabled = true;
    await act(async () => {
      const text = await file.text();
      const m = await post('/missions/import', text);
      if (mounted) notice.textContent = `Imported "${m.name}" as ${m.id}.`;
    });
    importBtn.disabled = false;
    load();
  });

  filter.addEventListener('change', () => {
    stateFilter = filter.value;
    load();
  });

  function buildRow(m) {
    const live = m.source === 'live';
    const btn = (action, label, attrs = {}) => el('button', { type: 'button', dataset: { action }, ...attrs }, label);
    const pct = m.duration > 0 ? Math.min(100, (100 * m.ticks) / m.duration) : 0;
    const tr = el('tr', { 'data-testid': 'mission-row', dataset: { id: m.id, state: m.state } },
      el('td', { class: 'name' }, el('a', { href: `#/missions/${m.id}` }, m.name), m.rerun_of ? el('div', { class: 'muted sub' }, `re-run of ${m.rerun_of}`) : null,
        m.error ? el('div', { class: 'sub err' }, m.error) : null),
      el('td', {}, el('span', { class: `badge state-${m.state}`, 'data-testid': 'state-badge' }, m.state)),
      el('td', {}, m.scenario ?? el('span', { class: 'muted' }, 'custom')),
      el('td', {}, m.planner),
      el('td', {}, m.source),
      el('td', { class: 'ticks' },
        el('span', {}, `${m.ticks} / ${m.duration}`),
        el('span', { class: 'bar', 'aria-hidden': 'true' }, el('span', { style: { width: `${pct}%` } }))),
      el('td', { class: 'created', title: m.created }, localTime(m.created)),
      el('td', { class: 'actions' },
        btn('open', 'Open', { onclick: () => { location.hash = `#/missions/${m.id}`; } }),
        btn('replay', 'Replay', { disabled: m.ticks === 0, title: m.ticks === 0 ? 'No ticks to replay yet' : 'Replay from the database', onclick: () => { location.hash = `#/missions/${m.id}/replay`; } }),
        btn('rerun', 'Re-run', { disabled: live, title: live ? 'A live mission has no truth to fly again' : 'A new simulated mission on the same truth and seed', onclick: () => rerun(m) }),
        btn('export', 'Export', { title: `Download ${m.id}.json`, onclick: () => exportMission(m) }),
        btn('delete', 'Delete', { class: 'danger', title: m.state === 'running' || m.state === 'paused' ? 'Stop the mission before deleting it' : 'Delete the mission and its data', onclick: () => confirmDelete(m) })));
    return tr;
  }

  function render() {
    const focus = document.activeElement;
    const focusRow = focus?.closest?.('tr[data-id]')?.dataset.id;
    const focusAction = focus?.dataset?.action;
    const seen = new Set();
    const ordered = [];
    for (const m of missions) {
      const key = JSON.stringify(m);
      let entry = rows.get(m.id);
      if (!entry || entry.key !== key) {
        entry = { tr: buildRow(m), key };
        rows.set(m.id, entry);
      }
      seen.add(m.id);
      ordered.push(entry.tr);
    }
    for (const id of [...rows.keys()]) if (!seen.has(id)) rows.delete(id);
    // Newest first.
    ordered.reverse();
    const same = ordered.length === tbody.children.length && ordered.every((tr, i) => tbody.children[i] === tr);
    if (!same) tbody.replaceChildren(...ordered);
    if (focusRow && focusAction && !tbody.contains(focus)) {
      tbody.querySelector(`tr[data-id="${focusRow}"] [data-action="${focusAction}"]`)?.focus();
    }
    const running = missions.filter((m) => m.state === 'running').length;
    info.textContent = `${missions.length} mission${missions.length === 1 ? '' : 's'}${running ? `, ${running} running` : ''}`;
    table.hidden = missions.length === 0;
    empty.hidden = missions.length !== 0;
    empty.replaceChildren(stateFilter
      ? `No missions in state ${stateFilter}.`
      : el('span', {}, 'No missions yet. ', el('a', { href: '#/new' }, 'Create one'), ' or import a bundle.'));
  }

  load();
  checkHealth();

  return () => {
    mounted = false;
    if (healthTimer) clearTimeout(healthTimer);
    if (timer) clearInterval(timer);
    timer = null;
    document.removeEventListener('visibilitychange', onVisibility);
    if (dialog.open) dialog.close();
  };
}
