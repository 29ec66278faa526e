// The map: a deck.gl Deck in an orthographic view over the mission's planar metric frame
// (x east, y north, metres), with pan and zoom by mouse, a grid whose step follows the
// zoom, a scale bar and a Fit button. The caller hands it layer lists (setLayers) only when
// its data changes; between changes nothing runs (see idle_frames.js). The workspace (its
// rectangle, and the search-area polygon when it has one) is the base layer, made again only
// when the workspace or the grid step changes. For a mission with a geodetic origin (setGeo)
// the server's basemap is drawn under everything (basemap.js) and the cursor's and the map
// centre's latitude and longitude are shown.
import { Deck, OrthographicView } from '@deck.gl/core';
import { SolidPolygonLayer } from '@deck.gl/layers';
import { SegmentLayer, segmentData } from './segment_layer.js';
import { el } from '../dom.js';
import { COLORS } from './colors.js';
import { formatMetres, niceBelow, niceStep } from './geometry.js';
import { idleFrames } from './idle_frames.js';
import { createBasemap } from './basemap.js';
import { formatLatLon } from '../geo/lat_lon.js';
import { enuFrame } from '../geo/enu.js';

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
  let frame = null; // the origin's local frame (enu.js), with setGeo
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
    const step = gridStepFor(viewState.zoom);
    if (step !== gridStep) {
      gridStep = step;
      baseLayers = makeBase();
      push();
    } else if (basemap) push();
    if (zoomed) onZoom?.(viewState.zoom);
  }

  // The grid step: a nice number of metres near 80 px at the current zoom.
  function gridStepFor(zoom) {
    return niceStep(80 / 2 ** zoom);
  }

  function updateScale() {
    const pxPerM = 2 ** viewState.zoom;
    const metres = niceBelow(120 / pxPerM);
    scale.querySelector('.bar').style.width = `${Math.round(metres * pxPerM)}px`;
    const centre = frame ? ` · ${formatLatLon(frame.fromPlane(viewState.target))}` : '';
    scale.querySelector('.text').textContent = formatMetres(metres) + centre;
  }

  // The view in metres: [xmin, ymin, xmax, ymax].
  function viewBox() {
    const { w, h } = size();
    const s = 2 ** viewState.zoom;
    const [cx, cy] = viewState.target;
    return [cx - w / 2 / s, cy - h / 2 / s, cx + w / 2 / s, cy + h / 2 / s];
  }

  function showLatLon(e, pinned) {
    if (!frame) return;
    const r = host.getBoundingClientRect();
    const vp = deck.getViewports?.()[0];
    if (!vp) return;
    const [x, y] = vp.unproject([e.clientX - r.left, e.clientY - r.top]);
    const g = frame.fromPlane([x, y]);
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
  // layer; with a search area the border is faint and the rectangle outside it shaded.
  function makeBase() {
    const { width: w, height: h, boundary } = workspace;
    const paths = [];
    if (gridVisible && gridStep > 0 && w / gridStep < 2000 && h / gridStep < 2000) {
      for (let x = gridStep; x < w; x += gridStep) paths.push({ path: [[x, 0], [x, h]], color: COLORS.grid, width: 1 });
      for (let y = gridStep; y < h; y += gridStep) paths.push({ path: [[0, y], [w, y]], color: COLORS.grid, width: 1 });
    }
    const grid = paths.length;
    const rect = [[0, 0], [w, 0], [w, h], [0, h]];
    paths.push({ path: [...rect, rect[0]], color: boundary ? COLORS.workspaceFaint : COLORS.workspace, width: boundary ? 1 : 2 });
    if (boundary) paths.push({ path: [...boundary, boundary[0]], color: COLORS.searchArea, width: 2.5 });
    baseCounts = { grid, workspace: 4, searchArea: boundary ? boundary.length : 0 };
    const layers = [new SegmentLayer({ id: 'workspace', data: segmentData(paths) })];
    if (boundary) {
      // the rectangle with the search area as its hole: where nothing is searched
      layers.unshift(new SolidPolygonLayer({
        id: 'outside-search-area',
        data: [{ polygon: [rect, boundary] }],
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

  // The box [xmin, ymin, xmax, ymax] that Fit shows: the search area, or the rectangle.
  function fitBox() {
    const b = workspace.boundary;
    if (!b) return [0, 0, workspace.width, workspace.height];
    const xs = b.map((p) => p[0]);
    const ys = b.map((p) => p[1]);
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
      gridStep = gridStepFor(viewState.zoom);
      baseLayers = makeBase();
      if (!userFitted) fit();
      push();
    },
    // origin: {lat, lon, alt}; info: an entry of /api/v1/basemaps, or null for none.
    setGeo(origin, info) {
      frame = enuFrame(origin);
      basemap?.destroy();
      basemap = info ? createBasemap({ basemap: info, origin, onLoad: () => push() }) : null;
      updateScale();
      push();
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
    get pxPerM() {
      return 2 ** viewState.zoom;
    },
    // Fits again unless the user panned or zoomed since the last fit.
    refit() {
      if (!userFitted) fit();
    },
    // Client pixel coordinates of a world point [x, y].
    toScreen([x, y]) {
      const vp = deck.getViewports?.()[0];
      const rect = host.getBoundingClientRect();
      if (!vp) return null;
      const [px, py] = vp.project([x, y, 0]);
      return [rect.left + px, rect.top + py];
    },
    // The world point under client pixel coordinates.
    toWorld([cx, cy]) {
      const vp = deck.getViewports?.()[0];
      const rect = host.getBoundingClientRect();
      if (!vp) return null;
      const [x, y] = vp.unproject([cx - rect.left, cy - rect.top]);
      return [x, y];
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
