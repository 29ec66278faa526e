// The map: a deck.gl Deck in an orthographic view over a plane (src/geo/projection.js): the
// mission's local metres (x east, y north) as they are, or, for a mission with a geodetic
// origin and a basemap (setGeo), Web Mercator metres relative to the origin. Pan and zoom by
// mouse, a grid of the local metres whose step follows the zoom, a scale bar in ground metres
// and a Fit button. The caller hands it layer lists (setLayers) only when its data changes,
// already in the plane (map.projection); between changes nothing runs (see idle_frames.js).
// The workspace (its rectangle, and the search-area polygon when it has one) is the base
// layer, made again only when the workspace, the plane or the grid step changes. With an
// origin the server's basemap is drawn under everything (basemap.js, each tile at its exact
// Mercator bounds) and the cursor's and the map centre's latitude and longitude are shown.
import { Deck, OrthographicView } from '@deck.gl/core';
import { SolidPolygonLayer } from '@deck.gl/layers';
import { SegmentLayer, segmentData } from './segment_layer.js';
import { el } from '../dom.js';
import { COLORS } from './colors.js';
import { formatMetres, niceBelow, niceStep } from './geometry.js';
import { idleFrames } from './idle_frames.js';
import { createBasemap } from './basemap.js';
import { formatLatLon } from '../geo/lat_lon.js';
import { identity, projectionFor } from '../geo/projection.js';

const MIN_ZOOM = -6;
const MAX_ZOOM = 7;

// opts.insets() -> {left, right, top, bottom}: pixels of the map covered by overlays (the
// legend), kept clear when fitting.
export function createMap(container, { onHover, onZoom, onError, keyboard = true, insets = () => ({}) } = {}) {
  const host = el('div', { class: 'map-canvas' });
  const scale = el('div', { class: 'map-scale', 'aria-hidden': 'true' }, el('span', { class: 'bar' }), el('span', { class: 'text' }));
  const fitButton = el('button', { type: 'button', class: 'map-fit', title: 'Fit the workspace in view', 'data-action': 'fit' }, 'Fit');
  const readout = el('div', { class: 'map-readout', 'data-testid': 'latlon-readout', hidden: true });
  container.append(host, scale, fitButton, readout);
  let proj = identity(); // the plane (projection.js); with setGeo, the origin's
  let basemap = null;
  let basemapVisible = true;

  let workspace = { width: 1000, height: 1000, boundary: null };
  let viewState = { target: [500, 500, 0], zoom: 0, minZoom: MIN_ZOOM, maxZoom: MAX_ZOOM };
  let gridStep = 0;
  let baseLayers = [];
  let baseCounts = { grid: 0, workspace: 0, searchArea: 0 }; // segments of the base layer, for tests
  let dataLayers = [];
  let userFitted = false;
  let gridVisible = true;
  let hot = false;

  const deck = new Deck({
    parent: host,
    views: new OrthographicView({ id: 'map', flipY: false }),
    controller: { dragRotate: false, keyboard, doubleClickZoom: true },
    viewState,
    useDevicePixels: true,
    deviceProps: { type: 'webgl', webgl: { preserveDrawingBuffer: true, antialias: true } },
    pickingRadius: 4,
    // onHover(info) returns whether the thing under the pointer is interactive
    getCursor: ({ isDragging }) => (isDragging ? 'grabbing' : hot ? 'pointer' : 'grab'),
    onViewStateChange: ({ viewState: vs }) => {
      setViewState(vs);
      return vs;
    },
    onHover: (info) => {
      hot = Boolean(onHover?.(info));
    },
    onError: (e) => onError?.(e),
    onLoad: () => {
      frames.wake(500);
      fit();
    },
    layers: [],
  });
  const frames = idleFrames(deck);

  const wakeEvents = ['pointermove', 'pointerdown', 'pointerup', 'wheel', 'pointerleave', 'keydown'];
  const wake = () => frames.wake();
  for (const e of wakeEvents) host.addEventListener(e, wake, { capture: true, passive: true });
  const resize = new ResizeObserver(() => {
    frames.wake(500);
    if (!userFitted) fit();
    else updateScale();
  });
  resize.observe(host);

  function size() {
    return { w: host.clientWidth || 1, h: host.clientHeight || 1 };
  }

  function setViewState(vs) {
    const zoomed = vs.zoom !== viewState.zoom;
    viewState = { ...vs, minZoom: MIN_ZOOM, maxZoom: MAX_ZOOM };
    deck.setProps({ viewState });
    frames.wake();
    updateScale();
    const step = gridStepFor();
    if (step !== gridStep) {
      gridStep = step;
      baseLayers = makeBase();
      push();
    } else if (basemap) push();
    if (zoomed) onZoom?.(viewState.zoom);
  }

  // Screen pixels per ground metre at the view's centre (the Mercator's scale factor at its
  // latitude; 2^zoom in the metric plane).
  function groundPxPerM(vs = viewState) {
    return 2 ** vs.zoom / proj.metresPerUnit(vs.target[1]);
  }

  // The grid step: a nice number of metres near 80 px at the current zoom.
  function gridStepFor() {
    return niceStep(80 / groundPxPerM());
  }

  function updateScale() {
    const pxPerM = groundPxPerM();
    const metres = niceBelow(120 / pxPerM);
    scale.querySelector('.bar').style.width = `${Math.round(metres * pxPerM)}px`;
    const centre = proj.frame ? ` · ${formatLatLon(proj.toLatLon(viewState.target))}` : '';
    scale.querySelector('.text').textContent = formatMetres(metres) + centre;
  }

  // The view in the plane's metres: [xmin, ymin, xmax, ymax].
  function viewBox() {
    const { w, h } = size();
    const s = 2 ** viewState.zoom;
    const [cx, cy] = viewState.target;
    return [cx - w / 2 / s, cy - h / 2 / s, cx + w / 2 / s, cy + h / 2 / s];
  }

  function showLatLon(e, pinned) {
    if (!proj.frame) return;
    const r = host.getBoundingClientRect();
    const vp = deck.getViewports?.()[0];
    if (!vp) return;
    const [x, y] = vp.unproject([e.clientX - r.left, e.clientY - r.top]);
    const g = proj.toLatLon([x, y]);
    readout.hidden = false;
    readout.textContent = formatLatLon(g);
    readout.dataset.lat = String(g.lat);
    readout.dataset.lon = String(g.lon);
    readout.classList.toggle('pinned', pinned);
  }
  host.addEventListener('pointermove', (e) => { if (!readout.classList.contains('pinned') || e.buttons) showLatLon(e, false); }, { passive: true });
  host.addEventListener('click', (e) => showLatLon(e, true));
  host.addEventListener('pointerleave', () => { if (!readout.classList.contains('pinned')) readout.hidden = true; });

  // The grid (when shown), the workspace's border and the search area's outline: one segment
  // layer; with a search area the border is faint and the rectangle outside it shaded. All in
  // local metres, projected (and densified) into the plane.
  function makeBase() {
    const { width: w, height: h, boundary } = workspace;
    const paths = [];
    if (gridVisible && gridStep > 0 && w / gridStep < 2000 && h / gridStep < 2000) {
      for (let x = gridStep; x < w; x += gridStep) paths.push({ path: [[x, 0], [x, h]], color: COLORS.grid, width: 1 });
      for (let y = gridStep; y < h; y += gridStep) paths.push({ path: [[0, y], [w, y]], color: COLORS.grid, width: 1 });
    }
    const grid = paths.length;
    const rect = proj.path([[0, 0], [w, 0], [w, h], [0, h], [0, 0]]);
    const ring = boundary ? proj.path([...boundary, boundary[0]]) : null;
    paths.push({ path: rect, color: boundary ? COLORS.workspaceFaint : COLORS.workspace, width: boundary ? 1 : 2 });
    if (boundary) paths.push({ path: ring, color: COLORS.searchArea, width: 2.5 });
    baseCounts = { grid, workspace: 4, searchArea: boundary ? boundary.length : 0 };
    for (let i = 0; i < grid; ++i) paths[i].path = proj.path(paths[i].path, 32);
    const layers = [new SegmentLayer({ id: 'workspace', data: segmentData(paths) })];
    if (boundary) {
      // the rectangle with the search area as its hole: where nothing is searched
      layers.unshift(new SolidPolygonLayer({
        id: 'outside-search-area',
        data: [{ polygon: [rect, ring] }],
        getPolygon: (d) => d.polygon,
        getFillColor: COLORS.outsideSearchArea,
      }));
    }
    return layers;
  }

  function push() {
    const under = basemap && basemapVisible ? basemap.layers(viewBox(), 2 ** viewState.zoom) : [];
    deck.setProps({ layers: [...under, ...baseLayers, ...dataLayers] });
    frames.wake();
  }

  // The box [xmin, ymin, xmax, ymax] (the plane's) that Fit shows: the search area, or the
  // rectangle.
  function fitBox() {
    const { width: w, height: h, boundary: b } = workspace;
    const pts = proj.path(b ? [...b, b[0]] : [[0, 0], [w, 0], [w, h], [0, h], [0, 0]]);
    const xs = pts.map((p) => p[0]);
    const ys = pts.map((p) => p[1]);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
  }

  // Fits the search area or the workspace (plus a margin) into the map.
  function fit(byUser = false) {
    if (byUser) userFitted = false;
    const { w, h } = size();
    const [x0, y0, x1, y1] = fitBox();
    const width = Math.max(x1 - x0, 1);
    const height = Math.max(y1 - y0, 1);
    let { left = 0, right = 0, top = 0, bottom = 0 } = insets() ?? {};
    if (w - left - right < w * 0.55) left = right = 0; // a narrow map: overlap the overlay
    if (h - top - bottom < h * 0.55) top = bottom = 0;
    const aw = w - left - right;
    const ah = h - top - bottom;
    const zoom = Math.max(MIN_ZOOM, Math.min(MAX_ZOOM, Math.log2(Math.min(aw / (width * 1.06), ah / (height * 1.06)))));
    const s = 2 ** zoom;
    // the box centred in the free area: shift the view's centre by half the insets
    const cx = x0 + width / 2 - (left - right) / 2 / s;
    const cy = y0 + height / 2 + (top - bottom) / 2 / s;
    setViewState({ target: [cx, cy, 0], zoom });
  }
  fitButton.onclick = () => fit(true);
  host.addEventListener('wheel', () => { userFitted = true; }, { passive: true });
  host.addEventListener('pointerdown', () => { userFitted = true; });

  return {
    deck,
    frames,
    setWorkspace(ws) {
      workspace = { width: ws.width, height: ws.height, boundary: ws.boundary?.length >= 3 ? ws.boundary : null };
      fitButton.title = workspace.boundary ? 'Fit the search area in view' : 'Fit the workspace in view';
      gridStep = gridStepFor();
      baseLayers = makeBase();
      if (!userFitted) fit();
      push();
    },
    // origin: {lat, lon, alt}; info: an entry of /api/v1/basemaps, or null for none. With both
    // the plane becomes Web Mercator: layers handed over before are in the old plane, so the
    // caller makes them again (setLayers) with map.projection.
    setGeo(origin, info) {
      const before = proj;
      const centre = before.inverse(viewState.target);
      const px = groundPxPerM();
      proj = projectionFor(origin, Boolean(info));
      basemap?.destroy();
      basemap = info ? createBasemap({ basemap: info, projection: proj, onLoad: () => push() }) : null;
      gridStep = gridStepFor();
      baseLayers = makeBase();
      if (!userFitted) fit();
      else {
        // the same place at the same ground scale in the new plane
        const target = [...proj.forward(centre), 0];
        setViewState({ ...viewState, target, zoom: Math.log2(px * proj.metresPerUnit(target[1])) });
      }
      updateScale();
      push();
    },
    // The plane the layers are drawn in (projection.js).
    get projection() {
      return proj;
    },
    setBasemapVisible(on) {
      basemapVisible = on;
      push();
    },
    hasBasemap: () => !!basemap,
    setGridVisible(on) {
      if (gridVisible === on) return;
      gridVisible = on;
      baseLayers = makeBase();
      push();
    },
    setLayers(layers) {
      dataLayers = layers;
      push();
    },
    fit: () => fit(true),
    // Segments drawn by the base layer: {grid, workspace, searchArea}.
    baseCounts: () => ({ ...baseCounts }),
    // Screen pixels per ground metre at the view's centre.
    get pxPerM() {
      return groundPxPerM();
    },
    // Fits again unless the user panned or zoomed since the last fit.
    refit() {
      if (!userFitted) fit();
    },
    // Client pixel coordinates of a world point [x, y] (local metres).
    toScreen([x, y]) {
      const vp = deck.getViewports?.()[0];
      const rect = host.getBoundingClientRect();
      if (!vp) return null;
      const [X, Y] = proj.forward([x, y]);
      const [px, py] = vp.project([X, Y, 0]);
      return [rect.left + px, rect.top + py];
    },
    // The world point (local metres) under client pixel coordinates.
    toWorld([cx, cy]) {
      const vp = deck.getViewports?.()[0];
      const rect = host.getBoundingClientRect();
      if (!vp) return null;
      const [x, y] = vp.unproject([cx - rect.left, cy - rect.top]);
      return proj.inverse([x, y]);
    },
    // Client pixel coordinates of a latitude and longitude (with an origin).
    latLonToScreen(lat, lon) {
      const vp = deck.getViewports?.()[0];
      const rect = host.getBoundingClientRect();
      if (!vp || !proj.frame) return null;
      const [px, py] = vp.project([...proj.fromLatLon(lat, lon), 0]);
      return [rect.left + px, rect.top + py];
    },
    destroy() {
      resize.disconnect();
      for (const e of wakeEvents) host.removeEventListener(e, wake, { capture: true });
      frames.detach();
      basemap?.destroy();
      deck.finalize();
      host.remove();
      scale.remove();
      fitButton.remove();
      readout.remove();
    },
  };
}
