// The editor map's plane (src/geo/projection.js: the mission's local metres, or Web Mercator
// metres relative to the origin once the mission has a geodetic origin and the server a
// basemap) and the conversions between the model's local metres and the SVG's pixels through
// it, exact both ways.
import { toLocal, toWorld, MIN_K, MAX_K } from './view.js';
import { clamp, snap } from './geometry.js';
import { projectionFor } from '../geo/projection.js';

// The workspace is anchored at the origin ([0, width] x [0, height]), so a search-area
// vertex west or south of it is moved onto the axis.
export const nonNegative = ([x, y]) => [Math.max(x, 0), Math.max(y, 0)];

export function createPlane(ctx, view) {
  // The plane: the metric one, or Web Mercator once there are an origin and a basemap. When
  // it changes (a file sets the origin), the view keeps its centre and its ground scale.
  let plane = { key: '', proj: projectionFor(null) };
  function syncPlane() {
    const o = ctx.model.def.origin;
    const info = o ? ctx.basemap?.() ?? null : null;
    const key = o ? `${o.lat},${o.lon},${o.alt ?? 0}|${info ? 'mercator' : 'metric'}` : '';
    if (key === plane.key) return plane.proj;
    const before = plane.proj;
    const proj = projectionFor(o, Boolean(info));
    if (view.w > 0) {
      const centre = before.inverse(toWorld(view, [view.w / 2, view.h / 2]));
      const kg = view.k / before.metresPerUnit(toWorld(view, [view.w / 2, view.h / 2])[1]);
      const c = proj.forward(centre);
      view.k = clamp(kg * proj.metresPerUnit(c[1]), MIN_K, MAX_K);
      view.x0 = c[0] - view.w / 2 / view.k;
      view.y0 = c[1] + view.h / 2 / view.k;
    }
    plane = { key, proj };
    return proj;
  }
  const proj = () => plane.proj;
  // local metres -> SVG pixels, and back (exactly, through the projection's inverse)
  const toPx = (p) => toLocal(view, plane.proj.forward(p));
  const fromPx = (local) => plane.proj.inverse(toWorld(view, local));
  // an SVG path through the projected (densified) points
  const pathD = (pts, close) => `M${plane.proj.path(close ? [...pts, pts[0]] : pts).map((p) => toLocal(view, p).join(' ')).join('L')}${close ? 'Z' : ''}`;
  // screen pixels per ground metre at the view's centre
  const kGround = () => view.k / plane.proj.metresPerUnit(toWorld(view, [view.w / 2, view.h / 2])[1]);
  const snapped = ([x, y]) => [snap(x, kGround()), snap(y, kGround())];
  return { sync: syncPlane, proj, toPx, fromPx, pathD, kGround, snapped };
}
