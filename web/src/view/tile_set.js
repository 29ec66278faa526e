// The tiles of one of the server's offline basemaps (an entry of GET /api/v1/basemaps: Web
// Mercator XYZ tiles at its `tiles` URL, the server's own route, so nothing is fetched off the
// machine) that cover a view of the map's Mercator plane (src/geo/projection.js: Web Mercator
// metres relative to the mission's origin): which ones (the zoom whose tile pixel is nearest
// the screen's, within the set's zooms, at most MAX_TILES), loaded once and kept (at most
// CACHE), each with its exact bounds in that plane (a tile is a rectangle of the Mercator
// plane, so it is placed, not warped). The live map draws them as deck.gl layers
// (basemap.js), the editor as SVG images.
import { mercLat, mercLon, tileX, tileY } from '../geo/projection.js';

const MERC_M_PER_PX_Z0 = 156543.03392804097; // 2 pi a / 256: Mercator metres per tile pixel at zoom 0
const MAX_TILES = 96;
const CACHE = 400;

const lonToX = (lon, z) => ((lon + 180) / 360) * 2 ** z;
const latToY = (lat, z) => {
  const r = (Math.max(-85.0511, Math.min(85.0511, lat)) * Math.PI) / 180;
  return ((1 - Math.asinh(Math.tan(r)) / Math.PI) / 2) * 2 ** z;
};

// projection: mercator(origin) of projection.js. onLoad() is called when a tile has loaded.
// Entries: {key, z, image (ImageBitmap), url (an object URL of the tile), bounds: [left,
// bottom, right, top] in the plane}.
export function createTileSet({ basemap, projection, onLoad }) {
  const [ox, oy] = projection.offset;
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
        slot.entry = { key, z, image, url: URL.createObjectURL(blob),
          bounds: [tileX(x, z) - ox, tileY(y + 1, z) - oy, tileX(x + 1, z) - ox, tileY(y, z) - oy] };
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
    // The zoom level whose tile pixels are nearest the screen's at pxPerUnit pixels per
    // Mercator metre.
    zoomFor(pxPerUnit) {
      const z = Math.round(Math.log2(MERC_M_PER_PX_Z0 * pxPerUnit * (globalThis.devicePixelRatio || 1)));
      return Math.max(basemap.minzoom, Math.min(basemap.maxzoom, z));
    },
    // The loaded entries for the view [xmin, ymin, xmax, ymax] (the plane's metres) at
    // pxPerUnit, coarser zooms first (they stand in, underneath, while the chosen zoom's tiles
    // load).
    visible(box, pxPerUnit) {
      tick += 1;
      const [xmin, ymin, xmax, ymax] = box;
      const [bw, bs, be, bn] = basemap.bounds;
      const west = Math.max(bw, mercLon(xmin + ox));
      const east = Math.min(be, mercLon(xmax + ox));
      const south = Math.max(bs, mercLat(ymin + oy));
      const north = Math.min(bn, mercLat(ymax + oy));
      if (!(west < east && south < north)) return [];
      const range = (zz) => {
        const n = 2 ** zz;
        return [Math.max(0, Math.floor(lonToX(west, zz))), Math.min(n - 1, Math.floor(lonToX(east, zz))),
          Math.max(0, Math.floor(latToY(north, zz))), Math.min(n - 1, Math.floor(latToY(south, zz)))];
      };
      let z = this.zoomFor(pxPerUnit);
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
