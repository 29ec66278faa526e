// The plane the maps draw in. Without a geodetic origin or without a basemap it is the
// mission's local metres (x east, y north) as they are: identity(frame) (with the origin's
// enu.js frame, if any, for the latitude and longitude read out). With both, mercator(origin): Web Mercator
// (EPSG:3857, the sphere of radius a = 6378137 m over WGS84 latitudes, as the tiles are cut)
// in metres relative to the origin's own Mercator point, so the numbers stay small enough for
// the GPU's 32-bit floats. A local point goes to the plane exactly: local metres -> latitude
// and longitude by the server's ENU formulas (enu.js) -> Mercator; and back: Mercator ->
// latitude and longitude -> local metres (enu.js's toPlane). Lines are densified before they
// are projected (a straight line of the tangent plane is a curve on the Mercator map), so no
// drawn piece is longer than MAX_PIECE ground metres.
//
// Both have: mercator (whether it is Mercator), frame (enu.js's frame of the origin, or
// null), forward([x, y]) -> [X, Y], inverse([X, Y]) -> [x, y], path(points) -> the projected
// (densified) points, array(Float32Array of x, y pairs) -> a Float32Array of X, Y pairs,
// metresPerUnit(Y) (ground metres per plane unit along a parallel at plane height Y: 1 in
// the metric plane), and with a frame toLatLon([X, Y]) -> {lat, lon} and fromLatLon(lat,
// lon) -> [X, Y].
import { enuFrame } from './enu.js';

const A = 6378137.0;
const F = 1 / 298.257223563;
const E2 = F * (2 - F);
const DEG = Math.PI / 180;
export const MAX_PIECE = 250; // m: a piece's sagitta on the map is under 2 mm

export function identity(frame = null) {
  return {
    mercator: false,
    frame,
    toLatLon: frame ? (p) => frame.fromPlane(p) : undefined,
    fromLatLon: frame ? (lat, lon) => frame.toPlane(lat, lon) : undefined,
    forward: (p) => p,
    inverse: (p) => p,
    path: (pts) => pts,
    array: (a) => a,
    metresPerUnit: () => 1,
  };
}

// Mercator metres of a latitude and longitude (absolute, on the sphere of radius a).
export const mercX = (lon) => A * lon * DEG;
export const mercY = (lat) => A * Math.asinh(Math.tan(lat * DEG));
// Latitude and longitude of absolute Mercator metres.
export const mercLon = (X) => X / A / DEG;
export const mercLat = (Y) => Math.atan(Math.sinh(Y / A)) / DEG;
// The tile grid's edges in absolute Mercator metres: column x, row y of zoom z (XYZ).
export const tileX = (x, z) => A * Math.PI * ((2 * x) / 2 ** z - 1);
export const tileY = (y, z) => A * Math.PI * (1 - (2 * y) / 2 ** z);

// Ground metres per Mercator metre along a parallel at latitude lat (WGS84): N cos(lat) / a.
export const groundPerMercator = (lat) => {
  const s = Math.sin(lat * DEG);
  return Math.cos(lat * DEG) / Math.sqrt(1 - E2 * s * s);
};

const wrap = (d) => ((((d + 180) % 360) + 360) % 360) - 180;

export function mercator(origin) {
  const frame = enuFrame(origin);
  const lon0 = Number(origin.lon);
  const Y0 = mercY(Number(origin.lat));
  const fromLatLon = (lat, lon) => [A * wrap(lon - lon0) * DEG, mercY(lat) - Y0];
  const toLatLon = ([X, Y]) => ({ lat: mercLat(Y + Y0), lon: wrap(lon0 + mercLon(X)) });
  const forward = ([x, y]) => {
    const g = frame.fromPlane([x, y]);
    return fromLatLon(g.lat, g.lon);
  };
  return {
    mercator: true,
    frame,
    // the origin's absolute Mercator point (the plane's [0, 0])
    offset: [A * lon0 * DEG, Y0],
    forward,
    inverse: (P) => {
      const g = toLatLon(P);
      return frame.toPlane(g.lat, g.lon);
    },
    toLatLon,
    fromLatLon,
    // maxPieces: at most that many pieces per segment (the grid's long lines take 32)
    path(pts, maxPieces = 512) {
      const out = [];
      for (let i = 0; i < pts.length; ++i) {
        const b = pts[i];
        if (i > 0) {
          const a = pts[i - 1];
          const n = Math.min(maxPieces, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / MAX_PIECE));
          for (let k = 1; k < n; ++k) out.push(forward([a[0] + ((b[0] - a[0]) * k) / n, a[1] + ((b[1] - a[1]) * k) / n]));
        }
        out.push(forward(b));
      }
      return out;
    },
    // the same as forward() point by point, without allocating (a particle frame)
    array(src) {
      const out = new Float32Array(src.length);
      const g = { lat: 0, lon: 0 };
      const l0 = lon0 * DEG;
      for (let i = 0; i + 1 < src.length; i += 2) {
        frame.fromPlaneRad(src[i], src[i + 1], g);
        let d = g.lon - l0;
        if (d > Math.PI) d -= 2 * Math.PI;
        else if (d < -Math.PI) d += 2 * Math.PI;
        out[i] = A * d;
        out[i + 1] = A * Math.atanh(Math.sin(g.lat)) - Y0;
      }
      return out;
    },
    metresPerUnit: (Y) => groundPerMercator(mercLat(Y + Y0)),
  };
}

// The plane for a definition's origin (or none) with or without a basemap.
export function projectionFor(origin, hasBasemap) {
  const ok = origin && Number.isFinite(Number(origin.lat)) && Number.isFinite(Number(origin.lon));
  if (!ok) return identity();
  return hasBasemap ? mercator(origin) : identity(enuFrame(origin));
}
