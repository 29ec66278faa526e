// The mission's local frame in the browser: metres (x east, y north) on the tangent plane at
// a geodetic origin {lat, lon, alt}, with the same exact WGS84 formulas as the server's
// api/formats/geodetic.h (geodetic <-> ECEF <-> ENU; a 2-D position sits on the plane z = 0, and a
// latitude/longitude goes to the plane's point on its ellipsoid normal), so a place read from
// a file or shown on the map is where the server's GeoJSON puts it.
const A = 6378137.0;
const F = 1 / 298.257223563;
const E2 = F * (2 - F);
const B = A * (1 - F);
const EP2 = E2 / (1 - E2);
const DEG = Math.PI / 180;

function toEcef(lat, lon, h) {
  const la = lat * DEG, lo = lon * DEG;
  const s = Math.sin(la);
  const n = A / Math.sqrt(1 - E2 * s * s);
  return [(n + h) * Math.cos(la) * Math.cos(lo), (n + h) * Math.cos(la) * Math.sin(lo), (n * (1 - E2) + h) * s];
}

// ECEF -> latitude and longitude in radians, into out ({lat, lon}); no allocation, for the
// map's per-frame particle positions.
function toGeodeticRad(x, y, z, out) {
  const p = Math.sqrt(x * x + y * y);
  let beta = Math.atan2(z, (1 - F) * p);
  let lat = 0;
  for (let i = 0; i < 10; ++i) {
    const sb = Math.sin(beta), cb = Math.cos(beta);
    lat = Math.atan2(z + EP2 * B * sb * sb * sb, p - E2 * A * cb * cb * cb);
    const next = Math.atan2((1 - F) * Math.sin(lat), Math.cos(lat));
    const done = Math.abs(next - beta) < 1e-15;
    beta = next;
    if (done) break;
  }
  out.lat = lat;
  out.lon = Math.atan2(y, x);
  return out;
}

function toGeodetic([x, y, z]) {
  const g = toGeodeticRad(x, y, z, {});
  return { lat: g.lat / DEG, lon: g.lon / DEG };
}

// frame = enuFrame({lat, lon, alt}); frame.toPlane(lat, lon) -> [x, y]; frame.fromPlane([x, y]) -> {lat, lon}
export function enuFrame(origin) {
  const alt = Number(origin.alt) || 0;
  const o = toEcef(origin.lat, origin.lon, alt);
  const la = origin.lat * DEG, lo = origin.lon * DEG;
  const sl = Math.sin(la), cl = Math.cos(la), so = Math.sin(lo), co = Math.cos(lo);
  const R = [[-so, co, 0], [-sl * co, -sl * so, cl], [cl * co, cl * so, sl]];
  const mul = (v) => R.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
  return {
    origin: { lat: origin.lat, lon: origin.lon, alt },
    toPlane(lat, lon) {
      const e = toEcef(lat, lon, 0);
      const d = mul([e[0] - o[0], e[1] - o[1], e[2] - o[2]]);
      const n = mul([Math.cos(lat * DEG) * Math.cos(lon * DEG), Math.cos(lat * DEG) * Math.sin(lon * DEG), Math.sin(lat * DEG)]);
      if (!(n[2] > 0)) return [NaN, NaN];
      const k = d[2] / n[2];
      return [d[0] - k * n[0], d[1] - k * n[1]];
    },
    fromPlane([x, y]) {
      const r = [o[0] + R[0][0] * x + R[1][0] * y, o[1] + R[0][1] * x + R[1][1] * y, o[2] + R[0][2] * x + R[1][2] * y];
      return toGeodetic(r);
    },
    // fromPlane's latitude and longitude in radians, into out ({lat, lon}), without allocating.
    fromPlaneRad(x, y, out) {
      return toGeodeticRad(o[0] + R[0][0] * x + R[1][0] * y, o[1] + R[0][1] * x + R[1][1] * y, o[2] + R[0][2] * x + R[1][2] * y, out);
    },
  };
}
