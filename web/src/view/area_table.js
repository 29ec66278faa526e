// The search readout of the current tick, the operator's main numbers: one row per prior
// cluster (`data-area`: its index) with its name, POA now and at the start, cumulative POD,
// objects found and still expected, and a summary line with P(all found) and the expected
// number not found, and the plan's predicted effect on both. The tick's `areas` and `mission` come from the server (the belief's
// exact figures; docs/api.md, "The search readout").
import { el } from '../dom.js';

const pct = (x) => (Number.isFinite(x) ? `${(100 * x).toFixed(1)}%` : '–');
const num = (x) => (Number.isFinite(x) ? x.toFixed(2) : '–');

export function createAreaTable(container) {
  const body = el('tbody');
  const summary = el('p', { class: 'area-summary', 'data-testid': 'search-summary' }, 'no readout yet');
  const outlook = el('p', { class: 'area-summary muted', 'data-testid': 'plan-outlook' });
  const table = el('table', { class: 'area-table', 'data-testid': 'area-table' },
    el('thead', {}, el('tr', {},
      el('th', {}, 'area'),
      el('th', { class: 'num', title: 'probability that an unfound object is in the area, now (at the start)' }, 'POA now (start)'),
      el('th', { class: 'num', title: 'cumulative probability of detection: share of the expected objects found or ruled out' }, 'POD'),
      el('th', { class: 'num', title: 'objects found (GM tracks of the area)' }, 'found'),
      el('th', { class: 'num', title: 'objects expected and not found' }, 'remaining'))),
    body);
  container.append(summary, outlook, el('div', { class: 'area-scroll' }, table));
  const rows = new Map();
  const setText = (node, text) => {
    if (node.textContent !== text) node.textContent = text;
  };

  return {
    // `plan`: the tick's plan in force, whose outlook (when present) predicts what flying it
    // does to P(all found) and the expected number remaining over its horizon.
    set(areas, mission, plan = null) {
      const o = plan?.outlook;
      setText(outlook, o
        ? `this plan, next ${o.horizon} steps: P(all found) ${pct(o.now.mission.p_all_found)} → ${pct(o.predicted.mission.p_all_found)}, remaining ${num(o.now.mission.expected_remaining)} → ${num(o.predicted.mission.expected_remaining)}`
        : '');
      if (mission) {
        setText(summary, `P(all found) ${pct(mission.p_all_found)} · expected remaining ${num(mission.expected_remaining)} of ${num(mission.expected_start)} · found ${num(mission.found)}` +
          (mission.found_outside > 0.005 ? ` (${num(mission.found_outside)} outside the areas)` : ''));
      } else setText(summary, 'no readout yet');
      const seen = new Set();
      for (const a of areas ?? []) {
        seen.add(a.cluster);
        let r = rows.get(a.cluster);
        if (!r) {
          const cells = [el('td'), el('td', { class: 'num' }), el('td', { class: 'num' }), el('td', { class: 'num' }), el('td', { class: 'num' })];
          r = { tr: el('tr', { 'data-area': String(a.cluster) }, ...cells), cells };
          rows.set(a.cluster, r);
          body.append(r.tr);
        }
        setText(r.cells[0], a.name);
        setText(r.cells[1], `${pct(a.poa)} (${pct(a.poa_start)})`);
        setText(r.cells[2], pct(a.pod));
        setText(r.cells[3], num(a.found));
        setText(r.cells[4], num(a.expected));
      }
      for (const [k, r] of rows) {
        if (!seen.has(k)) {
          r.tr.remove();
          rows.delete(k);
        }
      }
    },
  };
}
