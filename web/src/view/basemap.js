// The offline basemap under the live and replay maps of a mission with a geodetic origin:
// the tiles of tile_set.js, each a deck.gl BitmapLayer whose four corners are the tile's
// corners in the mission's local metres. The map itself stays in local metres, so the
// particles and lines keep their custom layers and the metric grid its exactness; a tile is
// warped onto the plane by its corners, and the error inside it (the Mercator's rows against
// the plane's across one tile) is below 0.1 tile pixel at the zooms of a search area.
import { BitmapLayer } from '@deck.gl/layers';
import { createTileSet } from './tile_set.js';

// basemap: one entry of /api/v1/basemaps; origin: the definition's {lat, lon, alt}.
export function createBasemap({ basemap, origin, onLoad }) {
  const set = createTileSet({ basemap, origin, onLoad });
  const layers = new WeakMap(); // entry -> its layer
  return {
    basemap,
    frame: set.frame,
    layers(box, pxPerM) {
      return set.visible(box, pxPerM).map((e) => {
        let l = layers.get(e);
        if (!l) {
          l = new BitmapLayer({ id: `basemap-${e.key}`, image: e.image, bounds: e.corners, pickable: false });
          layers.set(e, l);
        }
        return l;
      });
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
