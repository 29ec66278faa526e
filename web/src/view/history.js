// What the view remembers of a mission's ticks: per tick the agent position (and for a team
// every aircraft's, in the team's order), entropy,
// OSPA(2), hypotheses and P(all found) (for the trails and the charts over time), and per track label the
// mean and r over the ticks (for the hovered track's history). Ticks come in order most of
// the time (the stream), sometimes not (loaded pages, a replay seek).
import { get, request } from '../api.js';

// The index of the first entry of a sorted array `ts` with ts[i] >= t.
export function lowerBound(ts, t) {
  let lo = 0;
  let hi = ts.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] < t) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

// Columns sorted by t: put(t, row) inserts or replaces.
class Columns {
  constructor(names) {
    this.t = [];
    this.cols = Object.fromEntries(names.map((n) => [n, []]));
  }
  put(t, row) {
    const ts = this.t;
    let i = ts.length;
    if (i && ts[i - 1] >= t) i = lowerBound(ts, t);
    const replace = ts[i] === t;
    if (replace) for (const [k, col] of Object.entries(this.cols)) col[i] = row[k];
    else {
      ts.splice(i, 0, t);
      for (const [k, col] of Object.entries(this.cols)) col.splice(i, 0, row[k]);
    }
  }
  // Entries with t' <= t.
  upTo(t) {
    let n = lowerBound(this.t, t);
    if (this.t[n] === t) ++n;
    return n;
  }
  get length() {
    return this.t.length;
  }
}

export class MissionHistory {
  constructor() {
    this.ticks = new Columns(['x', 'y', 'team', 'entropy', 'ospa2', 'hypotheses', 'p_all_found']);
    this.tracks = new Map(); // label -> Columns(x, y, r, kind)
    this.tracksFromCsv = false;
  }

  addTick(tick, { estimates = true } = {}) {
    this.ticks.put(tick.t, {
      x: tick.agent?.x,
      y: tick.agent?.y,
      team: Array.isArray(tick.agents) ? tick.agents.map((a) => [a.agent?.x, a.agent?.y]) : undefined,
      entropy: tick.entropy,
      ospa2: tick.ospa2,
      hypotheses: tick.hypotheses,
      p_all_found: tick.mission?.p_all_found,
    });
    if (estimates) for (const e of tick.estimates ?? []) this.addEstimate(tick.t, e.label, e.mean[0], e.mean[1], e.r, e.kind);
  }

  addEstimate(t, label, x, y, r, kind) {
    let c = this.tracks.get(label);
    if (!c) this.tracks.set(label, (c = new Columns(['x', 'y', 'r', 'kind'])));
    c.put(t, { x, y, r, kind });
  }

  // The agent's positions at the ticks <= t.
  trail(t) {
    const n = this.ticks.upTo(t);
    const { x, y } = this.ticks.cols;
    const out = new Array(n);
    for (let i = 0; i < n; ++i) out[i] = [x[i], y[i]];
    return out;
  }

  // Aircraft i's positions (by its index in the team) at the ticks <= t that hold the team.
  teamTrail(i, t) {
    const n = this.ticks.upTo(t);
    const team = this.ticks.cols.team;
    const out = [];
    for (let k = 0; k < n; ++k) {
      const p = team[k]?.[i];
      if (p && Number.isFinite(p[0]) && Number.isFinite(p[1])) out.push(p);
    }
    return out;
  }

  series(name) {
    return { xs: this.ticks.t, ys: this.ticks.cols[name] };
  }

  // The path of a label's mean over the ticks <= t.
  trackPath(label, t) {
    const c = this.tracks.get(label);
    if (!c) return [];
    const n = c.upTo(t);
    const out = new Array(n);
    for (let i = 0; i < n; ++i) out[i] = [c.cols.x[i], c.cols.y[i]];
    return out;
  }

  // The stored tick before / after t (null at the ends).
  neighbour(t, dir) {
    const ts = this.ticks.t;
    if (!ts.length) return null;
    const i = lowerBound(ts, t);
    if (dir < 0) return i > 0 ? ts[i - 1] : null;
    const j = ts[i] === t ? i + 1 : i;
    return j < ts.length ? ts[j] : null;
  }

  get first() {
    return this.ticks.t[0] ?? null;
  }
  get last() {
    return this.ticks.t[this.ticks.t.length - 1] ?? null;
  }

  // Reads tracks.csv (t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y) as the track history.
  loadCsv(text) {
    const lines = text.split(/\r?\n/);
    const head = lines[0].split(',');
    const col = (n) => head.indexOf(n);
    const [it, il, ik, ir, ix, iy] = ['t', 'label', 'kind', 'r', 'x', 'y'].map(col);
    if ([it, il, ik, ir, ix, iy].some((i) => i < 0)) return 0;
    this.tracks.clear();
    let rows = 0;
    for (let i = 1; i < lines.length; ++i) {
      if (!lines[i]) continue;
      const f = lines[i].split(',').map((s) => s.replace(/^"|"$/g, ''));
      this.addEstimate(+f[it], f[il], +f[ix], +f[iy], +f[ir], f[ik]);
      ++rows;
    }
    this.tracksFromCsv = true;
    return rows;
  }
}

// Loads the stored ticks with t >= from page by page into the history; resolves with the
// number of ticks read. `alive()` false stops it (the view was closed).
export async function loadTicks(id, history, { from = 0, estimates = true, alive = () => true } = {}) {
  let next = from;
  let count = 0;
  while (next !== null && next !== undefined && alive()) {
    const page = await get(`/missions/${encodeURIComponent(id)}/ticks`, { from: next, limit: 250 });
    if (!alive()) break;
    for (const tick of page.ticks ?? []) history.addTick(tick, { estimates });
    count += page.ticks?.length ?? 0;
    next = page.next;
  }
  return count;
}

export async function loadTracksCsv(id, history) {
  const res = await request('GET', `/missions/${encodeURIComponent(id)}/tracks.csv`, undefined, { raw: true, headers: { Accept: 'text/csv, application/problem+json' } });
  return history.loadCsv(await res.text());
}
