// Plane geometry of the editor, in metres (x east, y north): Gaussian covariances from and
// to their axes, polygon checks, and "nice" steps for grids and scale bars.

// R diag(s1^2, s2^2) R^T with R the rotation by `angle` (radians, counter-clockwise from
// east), as the symmetric [[a, b], [b, c]] the API takes (entries rounded to 1e-3 m^2).
export function covFromAxes(s1, s2, angle) {
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  const v1 = s1 * s1;
  const v2 = s2 * s2;
  const r = (v) => Math.round(v * 1000) / 1000;
  const a = r(c * c * v1 + s * s * v2);
  const b = r(c * s * (v1 - v2));
  const d = r(s * s * v1 + c * c * v2);
  return [[a, b], [b, d]];
}

// The axes of a covariance: s1 >= s2 (standard deviations, m) and the angle of the first
// axis (radians in (-pi/2, pi/2]). A non-symmetric matrix uses its symmetric part.
export function axesFromCov(cov) {
  const a = Number(cov?.[0]?.[0]) || 0;
  const b = ((Number(cov?.[0]?.[1]) || 0) + (Number(cov?.[1]?.[0]) || 0)) / 2;
  const d = Number(cov?.[1]?.[1]) || 0;
  const mid = (a + d) / 2;
  const rad = Math.hypot((a - d) / 2, b);
  const l1 = Math.max(mid + rad, 0);
  const l2 = Math.max(mid - rad, 0);
  const angle = rad === 0 ? 0 : Math.atan2(2 * b, a - d) / 2;
  return { s1: Math.sqrt(l1), s2: Math.sqrt(l2), angle };
}

// Signed area (m^2, positive counter-clockwise) of a polygon [[x, y], ...].
export function polygonArea(vs) {
  let sum = 0;
  for (let i = 0; i < vs.length; ++i) {
    const [x1, y1] = vs[i];
    const [x2, y2] = vs[(i + 1) % vs.length];
    sum += x1 * y2 - x2 * y1;
  }
  return sum / 2;
}

function orient(p, q, r) {
  const v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
  return v > 0 ? 1 : v < 0 ? -1 : 0;
}

function onSegment(p, q, r) {
  return Math.min(p[0], r[0]) <= q[0] && q[0] <= Math.max(p[0], r[0]) &&
    Math.min(p[1], r[1]) <= q[1] && q[1] <= Math.max(p[1], r[1]);
}

// Whether the closed segments ab and cd meet.
export function segmentsIntersect(a, b, c, d) {
  const o1 = orient(a, b, c);
  const o2 = orient(a, b, d);
  const o3 = orient(c, d, a);
  const o4 = orient(c, d, b);
  if (o1 !== o2 && o3 !== o4) return true;
  if (o1 === 0 && onSegment(a, c, b)) return true;
  if (o2 === 0 && onSegment(a, d, b)) return true;
  if (o3 === 0 && onSegment(c, a, d)) return true;
  if (o4 === 0 && onSegment(c, b, d)) return true;
  return false;
}

// Why the polygon is not a simple polygon with an area, or null when it is one.
export function polygonProblem(vs) {
  if (vs.length < 3) return 'a polygon needs at least 3 vertices';
  const n = vs.length;
  for (let i = 0; i < n; ++i) {
    const a = vs[i];
    const b = vs[(i + 1) % n];
    if (a[0] === b[0] && a[1] === b[1]) return 'two consecutive vertices coincide';
    for (let j = i + 1; j < n; ++j) {
      // Neighbouring edges share a vertex; only non-adjacent ones may not meet.
      if (j === i + 1 || (i === 0 && j === n - 1)) continue;
      if (segmentsIntersect(a, b, vs[j], vs[(j + 1) % n])) return 'the polygon intersects itself';
    }
  }
  if (Math.abs(polygonArea(vs)) < 1e-9) return 'the polygon has no area';
  return null;
}

// The smallest 1, 2 or 5 times a power of ten that is >= v (v > 0).
export function niceStep(v) {
  const p = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of [1, 2, 5, 10]) if (m * p >= v * (1 - 1e-9)) return m * p;
  return 10 * p;
}

export const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// Rounds a world coordinate to a step that suits the zoom (k px per metre): 1 m, or 0.1 m
// when zoomed in beyond 5 px/m.
export function snap(v, k) {
  const step = k > 5 ? 0.1 : 1;
  return Math.round(v / step) * step;
}

// Formats an area in square metres for labels ("850 m^2", "12.4 ha", "1.52 km^2").
export function formatArea(m2) {
  const a = Math.abs(m2);
  if (a >= 1e6) return `${+(a / 1e6).toFixed(2)} km\u00b2`;
  if (a >= 1e4) return `${+(a / 1e4).toFixed(2)} ha`;
  return `${+a.toFixed(a >= 10 ? 0 : 1)} m\u00b2`;
}

// The search area in a few words: "6 vertices, 12.4 ha".
export const describeArea = (vs) => `${vs.length} vertices, ${formatArea(polygonArea(vs))}`;

// The box [xmin, ymin, xmax, ymax] of some points.
export function boxOf(pts) {
  let b = [Infinity, Infinity, -Infinity, -Infinity];
  for (const [x, y] of pts) b = [Math.min(b[0], x), Math.min(b[1], y), Math.max(b[2], x), Math.max(b[3], y)];
  return b;
}

// Formats a length in metres for labels ("250 m", "1.5 km").
export function formatMetres(m) {
  if (Math.abs(m) >= 1000) return `${+(m / 1000).toFixed(2)} km`;
  if (Math.abs(m) >= 1) return `${+m.toFixed(1)} m`;
  return `${+m.toFixed(2)} m`;
}
