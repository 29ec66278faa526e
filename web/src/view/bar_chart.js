// A bar chart on a canvas (2D): bar i has height values[i]; for the cardinality pmf of the
// current tick (n = 0, 1, ...), with its most likely n highlighted.
import { cssVar, short, sizeCanvas } from './canvas2d.js';

export function createBarChart(canvas, { color = '#1f6feb', highlight = '#ff5a00' } = {}) {
  let values = [];

  function draw() {
    const { ctx, w, h } = sizeCanvas(canvas);
    const pad = { l: 30, r: 6, t: 6, b: 16 };
    const ink = cssVar('--muted', '#5f6b7a');
    ctx.strokeStyle = cssVar('--line', '#d5d9e0');
    ctx.strokeRect(pad.l + 0.5, pad.t + 0.5, w - pad.l - pad.r - 1, h - pad.t - pad.b - 1);
    ctx.fillStyle = ink;
    ctx.font = '10px system-ui, sans-serif';
    const n = values.length;
    let hi = 0;
    let arg = -1;
    values.forEach((v, i) => { if (v > hi) { hi = v; arg = i; } });
    ctx.textAlign = 'right';
    ctx.textBaseline = 'top';
    ctx.fillText(short(hi), pad.l - 4, pad.t);
    if (!n || hi <= 0) return;
    const bw = (w - pad.l - pad.r) / n;
    const every = Math.max(1, Math.ceil(n / Math.max(1, Math.floor((w - pad.l - pad.r) / 22))));
    ctx.textAlign = 'center';
    for (let i = 0; i < n; ++i) {
      const bh = (values[i] / hi) * (h - pad.t - pad.b - 1);
      ctx.fillStyle = i === arg ? highlight : color;
      ctx.fillRect(pad.l + i * bw + Math.min(1, bw * 0.1), h - pad.b - bh, Math.max(1, bw - Math.min(2, bw * 0.2)), bh);
      if (i % every === 0) {
        ctx.fillStyle = ink;
        ctx.fillText(String(i), pad.l + (i + 0.5) * bw, h - pad.b + 3);
      }
    }
  }

  return {
    set(next) {
      values = next ?? [];
      draw();
    },
    redraw: draw,
  };
}
