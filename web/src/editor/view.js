// The map's viewport: k pixels per metre and the world point (x0, y0) at the SVG's top-left
// corner; y grows north, so screen y = (y0 - y) * k.
import { clamp } from './geometry.js';

export const MIN_K = 0.005;
export const MAX_K = 80;

export function createView() {
  return { k: 0.5, x0: -100, y0: 1300, w: 0, h: 0 };
}

export const toLocal = (v, [x, y]) => [(x - v.x0) * v.k, (v.y0 - y) * v.k];
export const toWorld = (v, [px, py]) => [v.x0 + px / v.k, v.y0 - py / v.k];

// Zooms by `factor` keeping the world point under local pixel (px, py) in place.
export function zoomAt(v, factor, px, py) {
  const [wx, wy] = toWorld(v, [px, py]);
  v.k = clamp(v.k * factor, MIN_K, MAX_K);
  v.x0 = wx - px / v.k;
  v.y0 = wy + py / v.k;
}

// Shows the box [xmin, xmax] x [ymin, ymax] whole, centred, with `margin` pixels around.
export function fitBox(v, [xmin, ymin, xmax, ymax], margin = 36) {
  if (v.w <= 0 || v.h <= 0) return;
  const bw = Math.max(xmax - xmin, 1);
  const bh = Math.max(ymax - ymin, 1);
  v.k = clamp(Math.min((v.w - 2 * margin) / bw, (v.h - 2 * margin) / bh), MIN_K, MAX_K);
  const cx = (xmin + xmax) / 2;
  const cy = (ymin + ymax) / 2;
  v.x0 = cx - v.w / 2 / v.k;
  v.y0 = cy + v.h / 2 / v.k;
}

// Keeps the world centre in place when the SVG changes size.
export function resize(v, w, h) {
  if (v.w > 0 && v.h > 0) {
    const [cx, cy] = toWorld(v, [v.w / 2, v.h / 2]);
    v.x0 = cx - w / 2 / v.k;
    v.y0 = cy + h / 2 / v.k;
  }
  v.w = w;
  v.h = h;
}
