// Plane geometry for the map: covariance ellipses, circles and nice grid steps.

// The eigen-decomposition of a symmetric 2x2 covariance: {l1, l2, angle} with l1 >= l2
// (the variances along the principal axes) and angle the direction of the first axis (rad).
export function eigen2(cov) {
  const a = cov[0][0];
  const b = (cov[0][1] + cov[1][0]) / 2;
  const d = cov[1][1];
  const tr = (a + d) / 2;
  const disc = Math.sqrt(Math.max(0, ((a - d) / 2) ** 2 + b * b));
  const l1 = Math.max(0, tr + disc);
  const l2 = Math.max(0, tr - disc);
  const angle = Math.abs(b) < 1e-12 ? (a >= d ? 0 : Math.PI / 2) : Math.atan2(l1 - a, b);
  return { l1, l2, angle };
}

// The k-sigma ellipse of a Gaussian (mean, cov) as a closed ring of n + 1 points [x, y].
export function covEllipse(mean, cov, k = 2, n = 48) {
  const { l1, l2, angle } = eigen2(cov);
  const ra = k * Math.sqrt(l1);
  const rb = k * Math.sqrt(l2);
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  const ring = new Array(n + 1);
  for (let i = 0; i <= n; ++i) {
    const th = (2 * Math.PI * i) / n;
    const u = ra * Math.cos(th);
    const v = rb * Math.sin(th);
    ring[i] = [mean[0] + c * u - s * v, mean[1] + s * u + c * v];
  }
  return ring;
}

export function circle(center, r, n = 64) {
  const ring = new Array(n + 1);
  for (let i = 0; i <= n; ++i) {
    const th = (2 * Math.PI * i) / n;
    ring[i] = [center[0] + r * Math.cos(th), center[1] + r * Math.sin(th)];
  }
  return ring;
}

// The smallest 1, 2 or 5 times a power of ten that is at least `min`.
export function niceStep(min) {
  if (!(min > 0)) return 1;
  const p = 10 ** Math.floor(Math.log10(min));
  for (const m of [1, 2, 5, 10]) if (m * p >= min) return m * p;
  return 10 * p;
}

// The largest 1, 2 or 5 times a power of ten that is at most `max`.
export function niceBelow(max) {
  if (!(max > 0)) return 1;
  const p = 10 ** Math.floor(Math.log10(max));
  for (const m of [5, 2, 1]) if (m * p <= max) return m * p;
  return p;
}

export function formatMetres(m) {
  return m >= 1000 ? `${+(m / 1000).toFixed(2)} km` : `${+m.toFixed(m < 1 ? 2 : 0)} m`;
}
