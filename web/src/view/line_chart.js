// A chart of one quantity over mission time on a canvas (2D): the line, min/max labels and
// the current t marked by a vertical line. A click reports the t under the pointer.
import { cssVar, short, sizeCanvas } from './canvas2d.js';

export function createLineChart(canvas, { color = '#1f6feb', onPick } = {}) {
  let state = { xs: [], ys: [], xMin: 0, xMax: 1, mark: null };
  const pad = { l: 38, r: 8, t: 6, b: 16 };

  function draw() {
    const { ctx, w, h } = sizeCanvas(canvas);
    const { xs, ys, xMin, xMax, mark } = state;
    const ink = cssVar('--muted', '#5f6b7a');
    const line = cssVar('--line', '#d5d9e0');
    let lo = Infinity;
    let hi = -Infinity;
    for (const y of ys) if (Number.isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { hi = lo + 1; lo -= 0; }
    const span = Math.max(1e-9, xMax - xMin);
    const X = (x) => pad.l + ((x - xMin) / span) * (w - pad.l - pad.r);
    const Y = (y) => h - pad.b - ((y - lo) / (hi - lo)) * (h - pad.t - pad.b);
    ctx.strokeStyle = line;
    ctx.lineWidth = 1;
    ctx.strokeRect(pad.l + 0.5, pad.t + 0.5, w - pad.l - pad.r - 1, h - pad.t - pad.b - 1);
    ctx.fillStyle = ink;
    ctx.font = '10px system-ui, sans-serif';
    ctx.textAlign = 'right';
    ctx.textBaseline = 'top';
    ctx.fillText(short(hi), pad.l - 4, pad.t);
    ctx.textBaseline = 'bottom';
    ctx.fillText(short(lo), pad.l - 4, h - pad.b);
    ctx.textBaseline = 'top';
    ctx.textAlign = 'left';
    ctx.fillText(short(xMin), pad.l, h - pad.b + 3);
    ctx.textAlign = 'right';
    ctx.fillText(short(xMax), w - pad.r, h - pad.b + 3);
    if (xs.length) {
      ctx.strokeStyle = color;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      let started = false;
      for (let i = 0; i < xs.length; ++i) {
        if (!Number.isFinite(ys[i])) { started = false; continue; }
        const px = X(xs[i]);
        const py = Y(ys[i]);
        if (started) ctx.lineTo(px, py);
        else { ctx.moveTo(px, py); started = true; }
      }
      ctx.stroke();
    }
    if (mark !== null && Number.isFinite(mark)) {
      const px = Math.round(X(mark)) + 0.5;
      ctx.strokeStyle = cssVar('--danger', '#c62828');
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(px, pad.t);
      ctx.lineTo(px, h - pad.b);
      ctx.stroke();
    }
  }

  const onClick = (ev) => {
    if (!onPick) return;
    const rect = canvas.getBoundingClientRect();
    const f = (ev.clientX - rect.left - pad.l) / Math.max(1, rect.width - pad.l - pad.r);
    if (f < 0 || f > 1) return;
    onPick(state.xMin + f * (state.xMax - state.xMin));
  };
  canvas.addEventListener('click', onClick);

  return {
    set(next) {
      state = { ...state, ...next };
      draw();
    },
    redraw: draw,
    destroy() {
      canvas.removeEventListener('click', onClick);
    },
  };
}
