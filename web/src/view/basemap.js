// The offline basemap under the live and replay maps of a mission with a geodetic origin:
// the tiles of tile_set.js, each a deck.gl BitmapLayer at its exact bounds in the map's Web
// Mercator plane (src/geo/projection.js). A Web Mercator tile is a rectangle of that plane,
// so it is drawn as it is, not warped.
import { BitmapLayer } from '@deck.gl/layers';
import { createTileSet } from './tile_set.js';

// basemap: one entry of /api/v1/basemaps; projection: the map's mercator(origin).
export function createBasemap({ basemap, projection, onLoad }) {
  const set = createTileSet({ basemap, projection, onLoad });
  return {
    basemap,
    // box: the view [xmin, ymin, xmax, ymax] in the plane; pxPerUnit: pixels per plane metre.
    // A new layer object per call, as deck.gl wants: it matches them to its state by id, and
    // unchanged props (the same image, the same bounds) upload nothing.
    layers(box, pxPerUnit) {
      return set.visible(box, pxPerUnit).map((e) =>
        new BitmapLayer({ id: `basemap-${e.key}`, image: e.image, bounds: e.bounds, pickable: false }));
    },
    destroy: () => set.destroy(),
  };
}

// The first basemap of the server whose bounds hold the origin, else the first, or null (none,
// or no such route).
export async function pickBasemap(get, origin) {
  try {
    const { basemaps } = await get('/basemaps');
    return basemaps.find((b) => origin.lon >= b.bounds[0] && origin.lon <= b.bounds[2] && origin.lat >= b.bounds[1] && origin.lat <= b.bounds[3])
      ?? basemaps[0] ?? null;
  } catch {
    return null;
  }
}
