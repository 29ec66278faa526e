// The editor map's basemap layer and its toolbar button (map_editor.js draws it under
// everything).
import { el } from '../dom.js';
import { s } from './svg.js';
import { toLocal, toWorld } from './view.js';
import { createTileSet } from '../view/tile_set.js';

export function createBasemap(ed) {
  const { ctx, view, svg, toolbar, hint, render } = ed;
  const { proj } = ed.plane;

  // The server's basemap under everything once the mission has an origin (and the server a
  // basemap; ctx.basemap() is its entry of /api/v1/basemaps or null): each tile an SVG image at
  // its exact bounds in the Mercator plane (tile_set.js).
  let tiles = null; // {key, set}
  let basemapOn = true;
  const basemapButton = el('button', { type: 'button', class: 'tool', hidden: true, 'aria-pressed': 'true', 'data-testid': 'editor-basemap',
    title: 'Show the basemap (the offline map of the ground) under the mission, or only the metric grid',
    onclick: () => { basemapOn = !basemapOn; basemapButton.setAttribute('aria-pressed', String(basemapOn)); render(); } }, 'Basemap');
  toolbar.insertBefore(basemapButton, hint);
  function basemapLayer() {
    const g = s('g', { class: 'basemap' });
    const o = ctx.model.def.origin;
    const info = ctx.basemap?.() ?? null;
    basemapButton.hidden = !(o && info);
    if (!o || !info) {
      svg.classList.remove('has-basemap');
      tiles?.set.destroy();
      tiles = null;
      return g;
    }
    const key = `${info.id}|${o.lat},${o.lon},${o.alt ?? 0}`;
    if (tiles?.key !== key) {
      tiles?.set.destroy();
      tiles = { key, set: createTileSet({ basemap: info, projection: proj(), onLoad: () => render() }) };
    }
    svg.classList.remove('has-basemap');
    if (!basemapOn) return g;
    const [wx0, wy1] = toWorld(view, [0, 0]);
    const [wx1, wy0] = toWorld(view, [view.w, view.h]);
    for (const e of tiles.set.visible([wx0, wy0, wx1, wy1], view.k)) {
      const [left, bottom, right, top] = e.bounds;
      const [x0, y0] = toLocal(view, [left, top]);
      const [x1, y1] = toLocal(view, [right, bottom]);
      g.append(s('image', { href: e.url, x: x0, y: y0, width: x1 - x0, height: y1 - y0, preserveAspectRatio: 'none' }));
    }
    g.dataset.tiles = String(g.childElementCount);
    svg.classList.toggle('has-basemap', g.childElementCount > 0);
    return g;
  }

  return { layer: basemapLayer, destroy: () => tiles?.set.destroy() };
}
