// The tiles of one of the server's offline basemaps (an entry of GET /api/v1/basemaps: Web
// Mercator XYZ tiles at its `tiles` URL, the server's own route, so nothing is fetched off the
// machine) that cover a view of the mission's local metres: which ones (the zoom whose tile
// pixel is nearest the screen's, within the set's zooms, at most MAX_TILES), loaded once and
// kept (at most CACHE), each with its four corners in local metres (Web Mercator -> WGS84 ->
// the tangent plane at the origin, src/geo/enu.js). The live map draws them as deck.gl
// layers (basemap.js), the editor as SVG images.
import { enuFrame } from '../geo/enu.js';

const EARTH_M_PER_PX_Z0 = 156543.03392804097; // 2 pi a / 256: metres per tile pixel at zoom 0 on the equator
const MAX_TILES = 96;
const CACHE = 400;

export const tileLon = (x, z) => (x / 2 ** z) * 360 - 180;
export const tileLat = (y, z) => (Math.atan(Math.sinh(Math.PI * (1 - (2 * y) / 2 ** z))) * 180) / Math.PI;
const lonToX = (lon, z) => ((lon + 180) / 360) * 2 ** z;
const latToY = (lat, z) => {
  const r = (Math.max(-85.0511, Math.min(85.0511, lat)) * Math.PI) / 180;
  return ((1 - Math.asinh(Math.tan(r)) / Math.PI) / 2) * 2 ** z;
};

// onLoad() is called when a tile has loaded. Entries: {key, z, image (ImageBitmap), url (an
// object URL of the tile), corners: [[left, bottom], [left, top], [right, top], [right, bottom]]}.
export function createTileSet({ basemap, origin, onLoad }) {
  const frame = enuFrame(origin);
  const tiles = new Map(); // "z/x/y" -> {entry | null, used}
  let tick = 0;
  let alive = true;

  function load(z, x, y, key) {
    const slot = { entry: null, used: tick };
    tiles.set(key, slot);
    const url = basemap.tiles.replace('{z}', z).replace('{x}', x).replace('{y}', y);
    fetch(url)
      .then((res) => (res.ok ? res.blob() : null))
      .then(async (blob) => {
        if (!blob || !alive) return;
        const image = await createImageBitmap(blob);
        if (!alive) return image.close();
        const corner = (cx, cy) => frame.toPlane(tileLat(cy, z), tileLon(cx, z));
        slot.entry = { key, z, image, url: URL.createObjectURL(blob),
          corners: [corner(x, y + 1), corner(x, y), corner(x + 1, y), corner(x + 1, y + 1)] };
        onLoad?.();
      })
      .catch(() => { /* a tile that does not load stays empty */ });
  }

  function drop(slot) {
    slot.entry?.image.close();
    if (slot.entry) URL.revokeObjectURL(slot.entry.url);
  }

  function evict() {
    if (tiles.size <= CACHE) return;
    const old = [...tiles.entries()].sort((a, b) => a[1].used - b[1].used).slice(0, tiles.size - CACHE);
    for (const [k, slot] of old) {
      drop(slot);
      tiles.delete(k);
    }
  }

  return {
    frame,
    // The zoom level whose tile pixels are nearest the screen's at pxPerM pixels per metre.
    zoomFor(pxPerM) {
      const mpp = EARTH_M_PER_PX_Z0 * Math.cos((origin.lat * Math.PI) / 180);
      const z = Math.round(Math.log2(mpp * pxPerM * (globalThis.devicePixelRatio || 1)));
      return Math.max(basemap.minzoom, Math.min(basemap.maxzoom, z));
    },
    // The loaded entries for the view [xmin, ymin, xmax, ymax] (metres) at pxPerM, coarser
    // zooms first (they stand in, underneath, while the chosen zoom's tiles load).
    visible(box, pxPerM) {
      tick += 1;
      const [xmin, ymin, xmax, ymax] = box;
      const corners = [[xmin, ymin], [xmin, ymax], [xmax, ymin], [xmax, ymax]].map((p) => frame.fromPlane(p));
      const [bw, bs, be, bn] = basemap.bounds;
      const west = Math.max(bw, Math.min(...corners.map((c) => c.lon)));
      const east = Math.min(be, Math.max(...corners.map((c) => c.lon)));
      const south = Math.max(bs, Math.min(...corners.map((c) => c.lat)));
      const north = Math.min(bn, Math.max(...corners.map((c) => c.lat)));
      if (!(west < east && south < north)) return [];
      const range = (zz) => {
        const n = 2 ** zz;
        return [Math.max(0, Math.floor(lonToX(west, zz))), Math.min(n - 1, Math.floor(lonToX(east, zz))),
          Math.max(0, Math.floor(latToY(north, zz))), Math.min(n - 1, Math.floor(latToY(south, zz)))];
      };
      let z = this.zoomFor(pxPerM);
      let r = range(z);
      while (z > basemap.minzoom && (r[1] - r[0] + 1) * (r[3] - r[2] + 1) > MAX_TILES) r = range(--z);
      const out = [];
      let missing = false;
      for (let x = r[0]; x <= r[1]; ++x) {
        for (let y = r[2]; y <= r[3]; ++y) {
          const key = `${z}/${x}/${y}`;
          const slot = tiles.get(key);
          if (!slot) load(z, x, y, key);
          else slot.used = tick;
          if (slot?.entry) out.push(slot.entry);
          else missing = true;
        }
      }
      if (missing) {
        const under = [...tiles.values()].filter((s) => s.entry && s.entry.z < z).map((s) => s.entry);
        under.sort((a, b) => a.z - b.z);
        out.unshift(...under);
      }
      evict();
      return out;
    },
    destroy() {
      alive = false;
      for (const slot of tiles.values()) drop(slot);
      tiles.clear();
    },
  };
}
