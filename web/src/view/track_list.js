// The track list of the current tick: label (with its map colour), kind, r and mean, one
// row per estimate (`data-label`), sorted by label. Hovering a row highlights the track on
// the map.
import { el } from '../dom.js';
import { cssColor, labelColor } from './colors.js';

function labelKey(label) {
  const m = /^([cb])(\d+):(\d+)$/.exec(label);
  return m ? [m[1], +m[2], +m[3]] : [label, 0, 0];
}
export function compareLabels(a, b) {
  const x = labelKey(a);
  const y = labelKey(b);
  return x[0] < y[0] ? -1 : x[0] > y[0] ? 1 : x[1] - y[1] || x[2] - y[2];
}

export function createTrackList(container, { onHover }) {
  const body = el('tbody');
  const count = el('span', { class: 'muted' });
  const table = el('table', { class: 'track-list', 'data-testid': 'track-list' },
    el('thead', {}, el('tr', {}, el('th', {}, 'label'), el('th', {}, 'kind'), el('th', { class: 'num' }, 'r'), el('th', { class: 'num' }, 'mean x, y (m)'))),
    body);
  container.append(el('h3', {}, 'Tracks ', count), el('div', { class: 'track-scroll' }, table));
  let hovered = null;
  const rows = new Map();
  const empty = el('tr', { class: 'empty' }, el('td', { colspan: 4, class: 'muted' }, 'no tracks'));
  const setText = (node, text) => {
    if (node.textContent !== text) node.textContent = text;
  };
  body.addEventListener('mouseover', (ev) => {
    const row = ev.target.closest('tr[data-label]');
    if (row && row.dataset.label !== hovered) onHover(row.dataset.label);
  });
  body.addEventListener('mouseleave', () => onHover(null));

  return {
    // Updates the rows in place (a row per label, kept across ticks).
    set(estimates, hot) {
      hovered = hot;
      const list = [...(estimates ?? [])].sort((a, b) => compareLabels(a.label, b.label));
      count.textContent = `(${list.length})`;
      const seen = new Set();
      let i = 0;
      for (const e of list) {
        seen.add(e.label);
        let row = rows.get(e.label);
        if (!row) {
          row = el('tr', { dataset: { label: e.label } },
            el('td', {}, el('span', { class: 'dot', style: { background: cssColor(labelColor(e.label)) } }), e.label),
            el('td'), el('td', { class: 'num' }), el('td', { class: 'num' }));
          rows.set(e.label, row);
        }
        const [, kind, r, mean] = row.children;
        row.dataset.kind = e.kind;
        row.classList.toggle('hot', e.label === hot);
        setText(kind, e.kind);
        setText(r, e.r.toFixed(3));
        setText(mean, `${e.mean[0].toFixed(1)}, ${e.mean[1].toFixed(1)}`);
        if (body.children[i] !== row) body.insertBefore(row, body.children[i] ?? null); // in label order
        ++i;
      }
      for (const [label, row] of rows) {
        if (!seen.has(label)) {
          row.remove();
          rows.delete(label);
        }
      }
      empty.hidden = list.length > 0;
      if (body.lastElementChild !== empty) body.append(empty);
    },
    highlight(hot) {
      hovered = hot;
      for (const row of body.querySelectorAll('tr[data-label]')) row.classList.toggle('hot', row.dataset.label === hot);
    },
  };
}
