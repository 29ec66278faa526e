// The cluster side panel of the mission editor: the truth choice (truth = prior, or another
// truth edited as a second layer), the cluster list of the layer being edited (names
// editable), and the selected cluster's editor (geometry fields and cardinality).
//
// ctx: {model(), layer(), setLayer(l), clusters(), selected(), select(i), base() ('/clusters'
//       or '/truth/clusters'), changed(kind, index, pointer), setTruthMode(mode),
//       dropRandomClusters()}
import { el } from '../dom.js';
import { polygonArea, polygonProblem } from './geometry.js';
import { expected, hasRandomClusters, isLive, setAxes } from './model.js';
import { mountCardinalityEditor } from './cardinality_editor.js';
import { formatLatLonVertices, latLonField, latLonMode, parseLatLonVertices } from './positions.js';

const TYPE_LABEL = { gaussian: 'Gaussian', uniform_polygon: 'polygon', grid: 'grid', mixture: 'mixture' };
const deg = (r) => +((r * 180) / Math.PI).toFixed(1);
const num = (v) => (Number.isFinite(v) ? String(+v.toFixed(2)) : '');

export function createClusterPanel(ctx) {
  const element = el('div', { class: 'cluster-panel' });
  let card = null;
  let geomInputs = [];

  function truthBlock() {
    const m = ctx.model();
    if (isLive(m) || hasRandomClusters(m)) return null;
    const radio = (value, text) => el('label', { class: 'radio' },
      el('input', {
        type: 'radio', name: 'truth-mode', value, checked: m.truthMode === value, 'data-pointer': '/truth',
        onchange: () => ctx.setTruthMode(value),
      }), text);
    const block = el('div', { class: 'truth-mode', role: 'radiogroup', 'aria-label': 'Ground truth' },
      el('span', { class: 'muted' }, 'Truth'),
      radio('prior', 'truth = prior'),
      radio('other', 'another truth'));
    if (m.truthMode !== 'other') return block;
    const layerBtn = (l, text) => el('button', {
      type: 'button', class: `layer-btn ${l}`, 'aria-pressed': String(ctx.layer() === l), 'data-testid': `layer-${l}`, dataset: { layerSwitch: l },
      title: l === 'truth' ? 'Edit the true clusters (drawn dashed) that the simulated ground truth is drawn from' : 'Edit the prior clusters given to the filter and the planner',
      onclick: () => ctx.setLayer(l),
    }, text);
    return el('div', {}, block, el('div', { class: 'layer-switch', role: 'group', 'aria-label': 'Layer' },
      el('span', { class: 'muted' }, 'Editing'), layerBtn('prior', 'Prior'), layerBtn('truth', 'Truth')));
  }

  function randomBlock() {
    const rc = ctx.model().def.random_clusters;
    return el('div', { class: 'note random-note', 'data-testid': 'random-clusters-note' },
      el('strong', {}, 'Clusters drawn per run. '),
      `This mission draws ${rc.min_clusters ?? 1} to ${rc.max_clusters ?? 6} clusters at random for every run ` +
      `(sigma ${rc.min_sigma ?? 1}..${rc.max_sigma ?? 64} m, at most ${rc.max_cardinality ?? 3} objects each, ` +
      `${rc.buffer ?? 100} m from the edge; prior = truth): there are no clusters to edit.`,
      el('div', {}, el('button', { type: 'button', onclick: () => ctx.dropRandomClusters(), title: 'Remove random_clusters and edit the clusters yourself' }, 'Edit clusters instead')));
  }

  function listBlock() {
    const list = ctx.clusters();
    const base = ctx.base();
    const truth = ctx.layer() === 'truth';
    const items = list.map((c, i) => {
      const nameInput = el('input', {
        type: 'text', value: c.name ?? '', 'data-pointer': `${base}/${i}/name`, 'aria-label': `Name of cluster ${i}`, class: 'cl-name',
        oninput: (e) => { c.name = e.target.value; ctx.changed('name', i, `${base}/${i}/name`); },
        onfocus: () => { if (ctx.selected() !== i) ctx.select(i, { keepFocus: true }); },
      });
      return el('li', {
        class: `cluster-item${ctx.selected() === i ? ' selected' : ''}${truth ? ' truth' : ''}`, 'data-testid': 'cluster-item', dataset: { index: i },
        onclick: (e) => { if (e.target.tagName !== 'INPUT' && e.target.tagName !== 'BUTTON') ctx.select(i); },
      },
      el('span', { class: 'swatch' }),
      nameInput,
      el('span', { class: 'cl-type muted' }, TYPE_LABEL[c.spatial?.type] ?? c.spatial?.type),
      el('span', { class: 'cl-exp muted', title: 'Expected count E[n]' }, `E ${expected(c.cardinality ?? []).toFixed(2)}`),
      el('button', { type: 'button', class: 'icon', title: 'Select', 'aria-label': `Select cluster ${i}`, dataset: { action: 'select-cluster' }, onclick: () => ctx.select(i) }, '\u25ce'),
      el('button', { type: 'button', class: 'icon danger', title: 'Remove the cluster (Delete)', 'aria-label': `Remove cluster ${i}`, dataset: { action: 'remove-cluster' }, onclick: () => ctx.remove(i) }, '\u00d7'));
    });
    return el('div', { class: 'cluster-list-wrap' },
      el('ul', { class: 'cluster-list', 'data-pointer': base }, items),
      list.length ? null : el('p', { class: 'muted empty' }, `No ${truth ? 'true ' : ''}clusters yet: draw a Gaussian (G) or a polygon (P) on the map.`));
  }

  function numberField(label, ptr, value, onset, attrs = {}) {
    const input = el('input', { type: 'number', step: attrs.step ?? 1, value: num(value), 'data-pointer': ptr, 'aria-label': label, ...attrs });
    input.addEventListener('input', () => {
      if (input.value.trim() === '' || !Number.isFinite(Number(input.value))) return;
      onset(Number(input.value));
    });
    return { input, label };
  }

  function editorBlock() {
    const list = ctx.clusters();
    const i = ctx.selected();
    geomInputs = [];
    card = null;
    if (i === null || !list[i]) return el('p', { class: 'muted hint' }, 'Select a cluster to edit its shape and cardinality.');
    const c = list[i];
    const base = `${ctx.base()}/${i}`;
    const sp = c.spatial ?? {};
    const changed = (what, ptr) => ctx.changed(what, i, ptr);
    const rows = [];
    if (sp.type === 'gaussian') {
      const mx = numberField('Mean x (m)', `${base}/spatial/mean/0`, sp.mean[0], (v) => { sp.mean = [v, sp.mean[1]]; changed('geometry', `${base}/spatial/mean`); });
      const my = numberField('Mean y (m)', `${base}/spatial/mean/1`, sp.mean[1], (v) => { sp.mean = [sp.mean[0], v]; changed('geometry', `${base}/spatial/mean`); });
      const cov = `${base}/spatial/cov`;
      const s1 = numberField('Sigma 1 (m)', cov, c.axes.s1, (v) => { if (v > 0) { setAxes(c, { ...c.axes, s1: v }); changed('geometry', cov); } }, { min: 0, step: 1, dataset: { part: 'sigma1' } });
      const s2 = numberField('Sigma 2 (m)', cov, c.axes.s2, (v) => { if (v > 0) { setAxes(c, { ...c.axes, s2: v }); changed('geometry', cov); } }, { min: 0, step: 1, dataset: { part: 'sigma2' } });
      const an = numberField('Rotation (\u00b0)', cov, deg(c.axes.angle), (v) => { setAxes(c, { ...c.axes, angle: (v * Math.PI) / 180 }); changed('geometry', cov); }, { step: 1, dataset: { part: 'angle' } });
      geomInputs = [[mx.input, () => sp.mean[0]], [my.input, () => sp.mean[1]], [s1.input, () => c.axes.s1], [s2.input, () => c.axes.s2], [an.input, () => deg(c.axes.angle)]];
      // with an origin: the mean as latitude and longitude (positions.js), unless switched to metres
      const geo = latLonMode(ctx.model());
      const meanLatLon = geo ? latLonField({
        label: 'Mean', ptr: `${base}/spatial/mean`, testid: 'latlon-mean',
        origin: () => ctx.model().def.origin,
        get: () => sp.mean,
        set: (p) => { sp.mean = p; changed('geometry', `${base}/spatial/mean`); },
      }) : null;
      if (geo) geomInputs = [[null, meanLatLon.refresh], ...geomInputs.slice(2)];
      const covText = el('div', { class: 'muted cov-text', 'data-testid': 'cov-text' });
      const covLine = () => `cov [[${sp.cov[0][0]}, ${sp.cov[0][1]}], [${sp.cov[1][0]}, ${sp.cov[1][1]}]] m\u00b2`;
      covText.textContent = covLine();
      geomInputs.push([covText, covLine]);
      rows.push(geo ? el('div', { class: 'block' }, el('span', { class: 'muted' }, 'Mean'), meanLatLon.element) : el('div', { class: 'geom-grid' },
        el('label', {}, 'Mean x', mx.input), el('label', {}, 'Mean y', my.input)),
      el('div', { class: 'geom-grid three field-group', 'data-pointer': cov, title: 'Covariance R diag(s1\u00b2, s2\u00b2) R\u1d40; the map shows the 1- and 2-sigma ellipses' },
        el('label', {}, '\u03c3\u2081 (m)', s1.input), el('label', {}, '\u03c3\u2082 (m)', s2.input), el('label', {}, 'rot. (\u00b0)', an.input)),
      covText);
    } else if (sp.type === 'uniform_polygon') {
      const ptr = `${base}/spatial/vertices`;
      // with an origin: "lat lon; ..." (positions.js), unless switched to metres
      const geo = latLonMode(ctx.model());
      const origin = () => ctx.model().def.origin;
      const text = el('textarea', { rows: 2, 'data-pointer': ptr, 'aria-label': geo ? 'Vertices: lat lon; lat lon; ...' : 'Vertices: x y; x y; ...', spellcheck: 'false', class: 'vertices' });
      const info = el('div', { class: 'muted' });
      const error = el('div', { class: 'field-error vertices-error', role: 'alert', hidden: true });
      const fill = () => {
        if (document.activeElement !== text) {
          text.value = geo ? formatLatLonVertices(sp.vertices, origin()) : sp.vertices.map((v) => `${+v[0].toFixed(1)} ${+v[1].toFixed(1)}`).join('; ');
        }
        info.textContent = `${sp.vertices.length} vertices, area ${Math.round(Math.abs(polygonArea(sp.vertices)))} m\u00b2`;
      };
      text.addEventListener('change', () => {
        let vs;
        if (geo) {
          const r = parseLatLonVertices(text.value, origin());
          error.textContent = r.error ? `Vertices: ${r.error}.` : '';
          error.hidden = !r.error;
          if (r.error) return;
          vs = r.value;
        } else {
          vs = text.value.split(';').map((p) => p.trim()).filter(Boolean).map((p) => p.split(/[\s,]+/).map(Number));
        }
        if (vs.some((v) => v.length !== 2 || v.some((x) => !Number.isFinite(x)))) {
          info.textContent = 'Give the vertices as "x y; x y; ..." (metres).';
          return;
        }
        const problem = polygonProblem(vs);
        sp.vertices = vs;
        changed('geometry', ptr);
        fill();
        if (problem) info.textContent += ` (${problem})`;
      });
      geomInputs = [[null, fill]];
      fill();
      rows.push(el('label', { class: 'block' }, geo ? 'Vertices (lat lon; ...)' : 'Vertices (x y; ...)', text), error, info);
    } else {
      rows.push(el('p', { class: 'muted' }, `A ${sp.type} density: drawn on the map and kept as it is (not editable here).`));
    }
    card = mountCardinalityEditor({
      pointer: `${base}/cardinality`,
      get: () => c.cardinality,
      set: (pmf) => { c.cardinality = pmf; ctx.changed('cardinality', i, `${base}/cardinality`); },
    });
    return el('div', { class: 'cluster-editor', 'data-testid': 'cluster-editor', dataset: { index: i, layer: ctx.layer() } },
      el('div', { class: 'editor-head' }, el('strong', {}, c.name || `cluster${i}`), el('span', { class: 'muted' }, ` ${TYPE_LABEL[sp.type] ?? sp.type}`)),
      el('div', { class: 'error-slot', dataset: { slot: base } }),
      rows,
      el('div', { class: 'sub-head' }, 'Cardinality P(n)'),
      card.element);
  }

  function render() {
    const m = ctx.model();
    const random = hasRandomClusters(m);
    element.replaceChildren(...[
      truthBlock(),
      random ? randomBlock() : null,
      random ? null : listBlock(),
      random ? null : editorBlock(),
    ].filter(Boolean));
  }

  // Updates the selected cluster's fields after a change made on the map.
  function refreshSelected() {
    for (const [input, value] of geomInputs) {
      if (!input) value();
      else if (input.tagName !== 'INPUT') input.textContent = value();
      else if (document.activeElement !== input) input.value = num(value());
    }
    card?.refresh();
    const i = ctx.selected();
    const c = ctx.clusters()[i];
    const item = element.querySelector(`.cluster-item[data-index="${i}"] .cl-exp`);
    if (item && c) item.textContent = `E ${expected(c.cardinality ?? []).toFixed(2)}`;
  }

  // The place for an error about the cluster at `ptr` (/clusters/2/spatial/cov), when it is
  // the selected one.
  function slotFor(ptr) {
    return element.querySelector(`.error-slot[data-slot="${ptr.match(/^(\/truth)?\/clusters\/\d+/)?.[0]}"]`);
  }

  return { element, render, refreshSelected, slotFor };
}
