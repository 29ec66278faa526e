// The cardinality editor of one cluster: the pmf P(n), n = 0..N, as bars whose tops are
// dragged (the other bars rescale so the sum stays 1), N grown or shrunk a bar at a time,
// presets (Poisson, binomial, uniform), E[n], and the pmf as text for the keyboard.
//
// mountCardinalityEditor({pointer, get: () => pmf, set(pmf)}) -> {element, refresh()}
import { el } from '../dom.js';
import { clamp } from './geometry.js';
import { expected } from './model.js';

const MAX_BARS = 201;

// P(n) = p and the other entries scaled (from `base`) so that the sum is 1.
export function setProbability(base, n, p) {
  const out = base.map((v) => Math.max(Number(v) || 0, 0));
  if (out.length === 1) return [1];
  p = clamp(p, 0, 1);
  const rest = out.reduce((t, v, i) => (i === n ? t : t + v), 0);
  for (let i = 0; i < out.length; ++i) {
    if (i === n) out[i] = p;
    else out[i] = rest > 1e-12 ? (out[i] * (1 - p)) / rest : (1 - p) / (out.length - 1);
  }
  return out;
}

const normalise = (v) => {
  const t = v.reduce((a, b) => a + b, 0);
  return t > 0 ? v.map((x) => x / t) : v.map(() => 1 / v.length);
};

function logFactorial(n) {
  let s = 0;
  for (let i = 2; i <= n; ++i) s += Math.log(i);
  return s;
}

// Poisson(lambda) truncated to 0..N, N grown (up to 200) until the cut tail is below 1e-3.
export function poisson(lambda, N) {
  const pmfAt = (n) => (lambda === 0 ? (n === 0 ? 1 : 0) : Math.exp(-lambda + n * Math.log(lambda) - logFactorial(n)));
  let n = Math.max(N, 0);
  let mass = 0;
  for (let i = 0; i <= n; ++i) mass += pmfAt(i);
  while (1 - mass > 1e-3 && n < MAX_BARS - 1) mass += pmfAt(++n);
  return normalise(Array.from({ length: n + 1 }, (_, i) => pmfAt(i)));
}

export function binomial(n, p) {
  const lc = (k) => logFactorial(n) - logFactorial(k) - logFactorial(n - k);
  return normalise(Array.from({ length: n + 1 }, (_, k) => {
    if (p === 0) return k === 0 ? 1 : 0;
    if (p === 1) return k === n ? 1 : 0;
    return Math.exp(lc(k) + k * Math.log(p) + (n - k) * Math.log(1 - p));
  }));
}

export const uniform = (N) => Array.from({ length: N + 1 }, () => 1 / (N + 1));

const fmt = (v) => (Number.isFinite(v) ? String(+v.toFixed(4)) : String(v));

export function mountCardinalityEditor({ pointer, get, set }) {
  const chart = el('div', { class: 'card-chart', 'data-pointer': pointer, role: 'group', 'aria-label': 'Cardinality distribution: drag a bar to set P(n)' });
  const axis = el('div', { class: 'card-axis' });
  const exp = el('span', { 'data-testid': 'card-expected' });
  const sum = el('span', { class: 'card-sum' });
  const count = el('span', { class: 'card-count' });
  const text = el('input', { type: 'text', class: 'card-text', 'data-pointer': pointer, 'aria-label': 'P(0), P(1), ... separated by commas', spellcheck: 'false' });
  const lambda = el('input', { type: 'number', min: '0', step: '0.1', value: '1', class: 'small', 'aria-label': 'Poisson lambda', 'data-param': 'lambda' });
  const binN = el('input', { type: 'number', min: '1', max: '200', step: '1', value: '3', class: 'small', 'aria-label': 'Binomial n', 'data-param': 'n' });
  const binP = el('input', { type: 'number', min: '0', max: '1', step: '0.05', value: '0.5', class: 'small', 'aria-label': 'Binomial p', 'data-param': 'p' });
  const uniN = el('input', { type: 'number', min: '0', max: '200', step: '1', value: '3', class: 'small', 'aria-label': 'Uniform N', 'data-param': 'N' });
  let dragging = null;

  const commit = (pmf) => {
    set(pmf);
    refresh();
  };

  function barsNeedRebuild(pmf) {
    return chart.children.length !== pmf.length;
  }

  function buildBars(pmf) {
    const cols = pmf.map((_, n) => {
      const bar = el('div', { class: 'card-bar', 'data-testid': 'card-bar', dataset: { n } });
      const label = el('span', { class: 'card-val' });
      return el('div', {
        class: 'card-col', dataset: { n }, tabindex: '0', role: 'slider',
        'aria-label': `P(${n})`, 'aria-valuemin': '0', 'aria-valuemax': '1',
        onpointerdown: (e) => startDrag(e, n),
        onkeydown: (e) => keyStep(e, n),
      }, label, bar);
    });
    chart.replaceChildren(...cols);
    const every = pmf.length <= 16 ? 1 : pmf.length <= 60 ? 5 : 10;
    axis.replaceChildren(...pmf.map((_, n) => el('span', {}, n % every === 0 ? String(n) : '')));
  }

  function refresh() {
    const pmf = get() ?? [];
    if (barsNeedRebuild(pmf)) buildBars(pmf);
    const showValues = pmf.length <= 12;
    pmf.forEach((v, n) => {
      const col = chart.children[n];
      const p = Number(v);
      const h = Number.isFinite(p) ? clamp(p, 0, 1) : 0;
      const bar = col.querySelector('.card-bar');
      bar.style.height = `${h * 100}%`;
      bar.dataset.p = String(p);
      col.setAttribute('aria-valuenow', String(+h.toFixed(4)));
      col.title = `P(${n}) = ${fmt(p)}`;
      col.querySelector('.card-val').textContent = showValues ? (h ? h.toFixed(2) : '0') : '';
      col.querySelector('.card-val').style.bottom = `${h * 100}%`;
    });
    const total = pmf.reduce((t, v) => t + (Number(v) || 0), 0);
    exp.textContent = expected(pmf).toFixed(3);
    sum.textContent = Math.abs(total - 1) > 1e-6 ? `sum ${+total.toFixed(6)} (must be 1)` : '';
    sum.classList.toggle('bad', Math.abs(total - 1) > 1e-6);
    count.textContent = `N = ${pmf.length - 1}`;
    if (document.activeElement !== text) text.value = pmf.map(fmt).join(', ');
  }

  function valueAt(e, col) {
    const r = col.getBoundingClientRect();
    const p = (r.bottom - e.clientY) / r.height;
    return Math.round(clamp(p, 0, 1) * 100) / 100;
  }

  function startDrag(e, n) {
    if (e.button !== 0) return;
    e.preventDefault();
    const col = e.currentTarget;
    col.focus({ preventScroll: true });
    col.setPointerCapture(e.pointerId);
    dragging = { n, col, base: [...get()] };
    const move = (ev) => {
      if (!dragging) return;
      commit(setProbability(dragging.base, n, valueAt(ev, col)));
    };
    const up = (ev) => {
      dragging = null;
      col.removeEventListener('pointermove', move);
      col.removeEventListener('pointerup', up);
      col.removeEventListener('pointercancel', up);
      if (col.hasPointerCapture(ev.pointerId)) col.releasePointerCapture(ev.pointerId);
    };
    col.addEventListener('pointermove', move);
    col.addEventListener('pointerup', up);
    col.addEventListener('pointercancel', up);
    move(e);
  }

  function keyStep(e, n) {
    const step = e.shiftKey ? 0.1 : 0.01;
    const pmf = get();
    let p = Number(pmf[n]) || 0;
    if (e.key === 'ArrowUp') p += step;
    else if (e.key === 'ArrowDown') p -= step;
    else if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
      const next = chart.children[n + (e.key === 'ArrowLeft' ? -1 : 1)];
      if (next) next.focus();
      e.preventDefault();
      return;
    } else return;
    e.preventDefault();
    commit(setProbability(pmf, n, Math.round(clamp(p, 0, 1) * 100) / 100));
    chart.children[n]?.focus();
  }

  function addBar() {
    const pmf = get();
    if (pmf.length >= MAX_BARS) return;
    commit([...pmf, 0]);
  }

  function removeBar() {
    const pmf = get();
    if (pmf.length <= 1) return;
    const kept = pmf.slice(0, -1).map((v) => Math.max(Number(v) || 0, 0));
    commit(normalise(kept));
  }

  text.addEventListener('change', () => {
    const vals = text.value.split(/[\s,;]+/).filter(Boolean).map(Number);
    if (!vals.length) return;
    set(vals);
    refresh();
    text.value = vals.map(fmt).join(', ');
  });

  const num = (input, lo, hi, dflt) => {
    const v = Number(input.value);
    return Number.isFinite(v) ? clamp(v, lo, hi) : dflt;
  };

  const element = el('div', { class: 'card-editor' },
    el('div', { class: 'card-plot' }, chart, axis),
    el('div', { class: 'card-row' },
      el('button', { type: 'button', title: 'Remove the last bar', 'aria-label': 'Remove a bar', dataset: { action: 'card-remove' }, onclick: removeBar }, '\u2212'),
      count,
      el('button', { type: 'button', title: 'Add a bar (n = N + 1)', 'aria-label': 'Add a bar', dataset: { action: 'card-add' }, onclick: addBar }, '+'),
      el('span', { class: 'card-exp' }, 'E[n] = ', exp),
      sum),
    el('label', { class: 'card-text-row' }, el('span', { class: 'muted' }, 'P(n)'), text),
    el('div', { class: 'card-presets' },
      el('span', { class: 'preset' },
        el('button', { type: 'button', dataset: { preset: 'poisson' }, title: 'Poisson(lambda) on 0..N (N grows until the cut tail is < 0.001)', onclick: () => commit(poisson(num(lambda, 0, 150, 1), get().length - 1)) }, 'Poisson'),
        el('label', {}, '\u03bb ', lambda)),
      el('span', { class: 'preset' },
        el('button', { type: 'button', dataset: { preset: 'binomial' }, title: 'Binomial(n, p) on 0..n', onclick: () => commit(binomial(Math.round(num(binN, 1, 200, 3)), num(binP, 0, 1, 0.5))) }, 'Binomial'),
        el('label', {}, 'n ', binN), el('label', {}, 'p ', binP)),
      el('span', { class: 'preset' },
        el('button', { type: 'button', dataset: { preset: 'uniform' }, title: 'Uniform on 0..N', onclick: () => commit(uniform(Math.round(num(uniN, 0, 200, 3)))) }, 'Uniform'),
        el('label', {}, '0..', uniN))));

  refresh();
  return { element, refresh };
}
