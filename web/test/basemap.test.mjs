// The offline basemap in a real browser: a server with `--basemap` (an MBTiles file made here
// with GDAL from a generated raster that has a magenta square and a cyan square at known
// latitudes and longitudes) draws its tiles under a mission with an origin, on a Web Mercator
// map; the live agent placed at the magenta square's latitude and longitude is drawn on the
// square's pixel within 2 px, at two zooms, and so is the agent moved to the cyan square 8 km
// from the origin; the lat/lon readout reads back a clicked point; the legend switches between
// the basemap and the metric grid. In the editor: a latitude and longitude typed for the agent's
// start lands on the square's pixel and gives the mission's local metres within 1 cm, a bad one
// is refused beside its field, and a click with the agent tool reads back the place; a team's
// two starts typed as the two squares' latitudes and longitudes are drawn on them, with their
// sensor rings as projected outlines; an origin typed in the editor's Origin fields (the tile
// set's corner) gives the Mercator map over the basemap, a bad latitude is refused, the stored
// definition has the origin, and cleared the editor is metric again.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { canvasCentroid, openPage, screenshotCentroid, shot, until, withServerAndBrowser } from './harness.mjs';
import { enuFrame } from '../src/geo/enu.js';

// The raster: 512 x 512 pixels over 8.50..8.58 E, 47.34..47.40 N (EPSG:4326), a magenta
// square of 9 x 9 pixels centred on pixel (256, 192) (3 km east, 4 km north of the south-west
// corner) and a cyan one centred on pixel (480, 48) (5.7 km east, 6.0 km north).
const W = 8.50, E = 8.58, S = 47.34, N = 47.40, PX = 512;
const at = (px, py) => ({ lon: W + (px + 0.5) * ((E - W) / PX), lat: N - (py + 0.5) * ((N - S) / PX) });
const MARK = at(256, 192);
const FAR = at(480, 48);
const dir = mkdtempSync(join(tmpdir(), 'unisat-basemap-'));
const mbtiles = join(dir, 'valley.mbtiles');
{
  const head = Buffer.from(`P6 ${PX} ${PX} 255\n`);
  const px = Buffer.alloc(PX * PX * 3);
  for (let y = 0; y < PX; ++y) {
    for (let x = 0; x < PX; ++x) {
      const i = (y * PX + x) * 3;
      const mark = Math.abs(x - 256) <= 4 && Math.abs(y - 192) <= 4;
      const far = Math.abs(x - 480) <= 4 && Math.abs(y - 48) <= 4;
      const line = x % 64 === 0 || y % 64 === 0;
      px[i] = mark ? 255 : far ? 0 : line ? 120 : 205;
      px[i + 1] = mark ? 0 : far ? 255 : line ? 140 : 222;
      px[i + 2] = mark ? 255 : far ? 255 : line ? 120 : 200;
    }
  }
  writeFileSync(join(dir, 'valley.ppm'), Buffer.concat([head, px]));
  execFileSync('/usr/bin/gdal_translate', ['-q', '-of', 'MBTILES', '-a_srs', 'EPSG:4326', '-a_ullr', `${W}`, `${N}`, `${E}`, `${S}`,
    '-co', 'TILE_FORMAT=PNG', '-co', 'NAME=Test valley', join(dir, 'valley.ppm'), mbtiles]);
  execFileSync('/usr/bin/gdaladdo', ['-q', '-r', 'average', mbtiles, '2', '4', '8']);
}

const env = withServerAndBrowser({ args: ['--basemap', mbtiles] });

// Pixel tests of the colours drawn: magenta (the square), cyan (the far square) and the agent's
// dot (COLORS.agent, 220 30 60).
const COLOURS = {
  magenta: 'd[i] > 180 && d[i + 1] < 90 && d[i + 2] > 180',
  cyan: 'd[i] < 90 && d[i + 1] > 180 && d[i + 2] > 180',
  agent: 'Math.abs(d[i] - 220) < 30 && Math.abs(d[i + 1] - 30) < 30 && Math.abs(d[i + 2] - 60) < 30 && d[i + 3] > 240',
};

// The centroid (client pixels) of the pixels of one colour of the map's WebGL canvas, and their count.
const centroid = (page, colour = 'magenta') => canvasCentroid(page, COLOURS[colour]);
const magenta = (page) => centroid(page, 'magenta');

// The centroid (client pixels) of one colour in a screenshot of an element (the editor's SVG).
const shotCentroid = (page, selector, colour) => screenshotCentroid(page, selector, COLOURS[colour]);

// Waits until the map has drawn a stable frame (two reads of the colour's centroid agree).
async function settled(page, colour, min = 9) {
  let last = null;
  return until(async () => {
    await page.waitForTimeout(150);
    const r = await centroid(page, colour);
    const ok = r.n >= min && last && Math.abs(r.x - last.x) < 0.05 && Math.abs(r.y - last.y) < 0.05 && r.n === last.n;
    last = r;
    return ok ? r : null;
  }, `the ${colour} pixels`);
}

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);

test('on a Web Mercator map the basemap is under a mission with an origin, and the agent is drawn on its place within 2 px, at two zooms and 8 km from the origin', async () => {
  const { basemaps } = await env.server.api('GET', '/basemaps');
  assert.equal(basemaps.length, 1);
  assert.equal(basemaps[0].name, 'Test valley');

  // A live mission whose origin is the raster's south-west corner; the agent is put at MARK.
  const origin = { lat: S, lon: W, alt: 0 };
  const frame = enuFrame(origin);
  const here = frame.toPlane(MARK.lat, MARK.lon);
  const there = frame.toPlane(FAR.lat, FAR.lon);
  assert.ok(Math.hypot(...there) > 8000, `the far square is ${Math.hypot(...there).toFixed(0)} m from the origin`);
  const { scenarios } = await env.server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  Object.assign(def, { source: 'live', name: 'over the valley', origin, workspace: { width: 6100, height: 6700 }, duration: 50 });
  delete def.truth;
  delete def.random_clusters;
  delete def.random_start;
  def.agent = { ...def.agent, start: here };
  const m = await env.server.api('POST', '/missions', def);
  await env.server.api('POST', `/missions/${m.id}/start`);
  await env.server.api('POST', `/missions/${m.id}/scans`, { t: 0, agent: { x: here[0], y: here[1] }, detections: [] });

  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${m.id}`);
  await page.waitForFunction(() => window.__unisatView?.basemap() === 'valley' && window.__unisatView.t === 0);
  assert.equal(await page.evaluate(() => window.__unisatView.plane()), 'mercator');
  // The legend switched the grid off for the basemap.
  assert.equal(await page.isChecked('[data-testid=legend] input[data-layer=basemap]'), true);
  assert.equal(await page.isChecked('[data-testid=legend] input[data-layer=grid]'), false);
  assert.match(await page.textContent('[data-testid=legend] [data-group=basemap]'), /Basemap: Test valley/);

  for (const k of ['prior', 'particles', 'plan', 'agent', 'tracks', 'detections', 'truth']) await page.evaluate((key) => window.__unisatView.setVisible(key, false), k);
  const hooks = (fn, arg) => page.evaluate(fn, arg);
  const viaLatLon = (g) => hooks(([a, b]) => window.__unisatView.latLonToScreen(a, b), [g.lat, g.lon]);
  const viaLocal = (p) => hooks((q) => window.__unisatView.toScreen(q), p);
  const mPerPx = () => hooks(() => {
    const p = window.__unisatView.toScreen([0, 0]);
    const q = window.__unisatView.toScreen([100, 0]);
    return 100 / Math.hypot(q[0] - p[0], q[1] - p[1]);
  });
  const report = [];
  // The tiles alone: where they put a square; the map's own place for its latitude and
  // longitude and for its local metres; then the agent's dot drawn alone (basemap off).
  async function check(what, colour, g, local) {
    await page.evaluate(() => window.__unisatView.setVisible('basemap', true));
    await page.evaluate(() => window.__unisatView.setVisible('agent', false));
    const mark = await settled(page, colour);
    const a = await viaLatLon(g);
    const b = await viaLocal(local);
    await page.evaluate(() => window.__unisatView.setVisible('basemap', false));
    await page.evaluate(() => window.__unisatView.setVisible('agent', true));
    const dot = await settled(page, 'agent', 20);
    const m = [mark.x, mark.y];
    const off = { latLon: dist(a, m), local: dist(b, m), agent: dist([dot.x, dot.y], m) };
    report.push(`${what}: the ${colour} square (${mark.n} px) to its lat/lon ${off.latLon.toFixed(2)} px, to its local metres ${off.local.toFixed(2)} px, to the agent's dot ${off.agent.toFixed(2)} px (${(await mPerPx()).toFixed(2)} m/px)`);
    for (const [k, v] of Object.entries(off)) assert.ok(v <= 2, `${what}: ${k} is ${v.toFixed(2)} px from the ${colour} square`);
    return mark;
  }

  // Zoom 1 (fitted): the agent at MARK; the readout reads back a click on the square's centre.
  await check('fitted, 5 km from the origin', 'magenta', MARK, here);
  await shot(page, 'live-basemap');
  await page.evaluate(() => window.__unisatView.setVisible('basemap', true));
  await page.evaluate(() => window.__unisatView.setVisible('agent', false));
  const mark = await settled(page, 'magenta');
  await page.mouse.click(mark.x, mark.y);
  const readout = page.locator('[data-testid=latlon-readout]');
  const lat = Number(await readout.getAttribute('data-lat'));
  const lon = Number(await readout.getAttribute('data-lon'));
  const back = frame.toPlane(lat, lon);
  const mpp = await mPerPx();
  assert.ok(dist(back, here) <= 2 * mpp, `readout ${lat}, ${lon} is ${dist(back, here).toFixed(2)} m from the square (${mpp.toFixed(2)} m/px)`);
  const world = await hooks((p) => window.__unisatView.toWorld(p), [mark.x, mark.y]);
  assert.ok(dist(world, here) <= 2 * mpp, `the click's local metres ${world}`);
  assert.match(await readout.textContent(), /^47\.\d{6}° N, 8\.\d{6}° E$/);
  assert.match(await page.textContent('.map-scale .text'), /° N, .*° E/);

  // The agent flies to the far square: drawn there too.
  await env.server.api('POST', `/missions/${m.id}/scans`, { t: 1, agent: { x: there[0], y: there[1] }, detections: [] });
  await page.waitForFunction(() => window.__unisatView.t === 1);
  const far = await check('fitted, 8 km from the origin', 'cyan', FAR, there);

  // Zoom 2: wheel steps in over the far square, to about 2.5x (the tiles of the next zoom
  // level, still within the set's zooms: beyond its maxzoom a magnified tile's own pixels, some
  // 10 m here, would be what is measured).
  const before = await mPerPx();
  await page.mouse.move(far.x, far.y);
  for (let i = 0; i < 3; ++i) {
    await page.mouse.wheel(0, -100);
    await page.waitForTimeout(150);
  }
  const after = await until(async () => {
    const v = await mPerPx();
    return v < before / 1.8 ? v : null;
  }, 'the map zoomed in');
  assert.ok(after > before / 5, `zoomed in ${(before / after).toFixed(1)}x`);
  await check(`zoomed in ${(before / after).toFixed(1)}x, 8 km from the origin`, 'cyan', FAR, there);
  // The scale bar shows ground metres: its bar is as long as its metres at the view's scale.
  const bar = await page.$eval('.map-scale .bar', (b) => b.getBoundingClientRect().width);
  const text = await page.textContent('.map-scale .text');
  const metres = Number(text.match(/^([\d.]+) (k?m)/)[1]) * (/^[\d.]+ km/.test(text) ? 1000 : 1);
  const ground = await mPerPx();
  assert.ok(Math.abs(bar * ground - metres) <= 1.5 * ground, `scale bar ${bar} px for ${text} at ${ground.toFixed(3)} m/px`);
  console.log(report.join('\n'));

  // The switch: the grid back (the local metric grid, projected), the basemap off.
  await page.uncheck('[data-testid=legend] input[data-layer=basemap]');
  await page.check('[data-testid=legend] input[data-layer=grid]');
  await page.evaluate(() => window.__unisatView.setVisible('agent', false));
  await until(async () => (await magenta(page)).n + (await centroid(page, 'cyan')).n === 0, 'no basemap');
  assert.ok((await page.evaluate(() => window.__unisatView.base().grid)) > 0, 'the grid is drawn');

  // The replay draws on the same Mercator map: tick 1's agent on the far square.
  await env.server.api('POST', `/missions/${m.id}/stop`);
  await page.goto(`${env.server.url}/#/missions/${m.id}/replay`);
  await page.waitForFunction(() => window.__unisatView?.mode === 'replay' && window.__unisatView.replay?.state && window.__unisatView.basemap() === 'valley');
  // (two ticks: tick 1 is also where the replay ends)
  await page.fill('[data-testid=jump-tick]', '1');
  await page.press('[data-testid=jump-tick]', 'Enter');
  await page.waitForFunction(() => window.__unisatView.t === 1);
  assert.equal(await page.evaluate(() => window.__unisatView.plane()), 'mercator');
  for (const k of ['prior', 'particles', 'plan', 'tracks', 'detections', 'truth']) await page.evaluate((key) => window.__unisatView.setVisible(key, false), k);
  await check('replay, fitted, 8 km from the origin', 'cyan', FAR, there);
  console.log(report.at(-1));
  assert.deepEqual(errors, []);
});

test('a mission without an origin keeps the metric view', async () => {
  const { scenarios } = await env.server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  Object.assign(def, { name: 'metric', duration: 5, speed: 0, source: 'simulated' });
  const m = await env.server.api('POST', '/missions', def);
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${m.id}`);
  await page.waitForFunction(() => window.__unisatView?.mission?.state === 'draft');
  await page.waitForTimeout(500);
  assert.equal(await page.evaluate(() => window.__unisatView.basemap()), null);
  assert.equal(await page.evaluate(() => window.__unisatView.plane()), 'metric');
  assert.equal(await page.isVisible('[data-testid=legend] [data-group=basemap]'), false);
  assert.doesNotMatch(await page.textContent('.map-scale .text'), /°/);
  assert.deepEqual(errors, []);
});

test('the editor: a Web Mercator map once a file sets the origin; lat/lon read out, typed and clicked', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  assert.equal(await page.locator('[data-testid=editor-map] .basemap image').count(), 0, 'no origin, no basemap');
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'metric');
  assert.equal(await page.isVisible('[data-pointer="/agent/start/0"]'), true, 'metres without an origin');
  // A polygon with a hole: the hole cannot be kept, and the screen says so.
  const area = { type: 'FeatureCollection', features: [{ type: 'Feature', properties: { name: 'valley floor' },
    geometry: { type: 'Polygon', coordinates: [[[8.52, 47.35], [8.56, 47.35], [8.56, 47.39], [8.52, 47.39], [8.52, 47.35]],
      [[8.530, 47.360], [8.535, 47.360], [8.535, 47.365], [8.530, 47.365], [8.530, 47.360]]] } },
  { type: 'Feature', properties: { name: 'seen' }, geometry: { type: 'Point', coordinates: [8.545, 47.372] } }] };
  await page.evaluate((text) => window.__unisatEditor.importFile(new File([text], 'valley.geojson')), JSON.stringify(area));
  await until(async () => (await page.locator('[data-testid=editor-map] .basemap image').count()) > 0, 'basemap tiles in the editor');
  assert.match(await page.textContent('[data-testid=geo-notice]'), /^valley\.geojson: its 1 hole was not used \(area 1 \(valley floor\): 1\)/);
  assert.equal(await page.isVisible('[data-testid=geo-notice]'), true);
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'mercator');
  assert.equal(await page.isVisible('[data-testid=editor-basemap]'), true);
  const origin = await page.evaluate(() => window.__unisatEditor.origin());
  const frame = enuFrame(origin);
  // the file's origin fills the Origin fields
  assert.equal(Number(await page.inputValue('[data-testid=origin-lat]')).toFixed(6), origin.lat.toFixed(6));
  assert.equal(Number(await page.inputValue('[data-testid=origin-lon]')).toFixed(6), origin.lon.toFixed(6));
  const box = await page.locator('[data-testid=editor-map]').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  assert.match(await page.textContent('[data-testid=cursor-readout]'), /m · 47\.\d{6}° N, 8\.\d{6}° E$/);
  assert.match(await page.textContent('[data-testid=scale-latlon]'), /^47\.\d{6}° N, 8\.\d{6}° E$/);

  // Where the tiles put the magenta square, and the editor's own place for its lat/lon.
  const sel = '[data-testid=editor-map]';
  const mark = await until(async () => {
    const r = await shotCentroid(page, sel, 'magenta');
    return r.n >= 9 ? r : null;
  }, 'the square in the editor');
  const viaLatLon = await page.evaluate(([a, b]) => window.__unisatEditor.latLonToScreen(a, b), [MARK.lat, MARK.lon]);
  assert.ok(dist(viaLatLon, [mark.x, mark.y]) <= 2, `the editor puts the square's lat/lon ${dist(viaLatLon, [mark.x, mark.y]).toFixed(2)} px from the tiles' place`);
  const here = frame.toPlane(MARK.lat, MARK.lon);

  // A click with the agent tool on the square: the start's local metres are the square's.
  const mPerPx = await page.evaluate(() => {
    const p = window.__unisatEditor.toScreen([0, 0]);
    const q = window.__unisatEditor.toScreen([100, 0]);
    return 100 / Math.hypot(q[0] - p[0], q[1] - p[1]);
  });
  await page.keyboard.press('s');
  await page.mouse.click(mark.x, mark.y);
  const clicked = (await page.evaluate(() => window.__unisatEditor.definition())).agent.start;
  assert.ok(dist(clicked, here) <= 2 * mPerPx + 1, `a click on the square put the start at ${clicked}, ${dist(clicked, here).toFixed(2)} m from it (${mPerPx.toFixed(2)} m/px)`);
  assert.ok(Math.abs(Number(await page.getAttribute('[data-testid=cursor-readout]', 'data-lat')) - MARK.lat) * 111e3 <= 2 * mPerPx + 1, 'the readout at the click');
  await page.keyboard.press('v');

  // The start typed as latitude and longitude: positions are in lat/lon with an origin.
  assert.equal(await page.inputValue('[data-testid=positions-mode]'), 'latlon');
  assert.equal(await page.isVisible('[data-pointer="/agent/start/0"]'), false, 'the metre fields give way');
  const field = '[data-testid=latlon-agent-start]';
  // a bad value: refused beside the field, naming it; nothing changes
  await page.fill(`${field} input[data-part=lat]`, '95');
  assert.match(await page.textContent(`${field} .latlon-error`), /^Start latitude: 95 is not a latitude \(-90 to 90°\)$/);
  await page.fill(`${field} input[data-part=lat]`, '47.3x');
  assert.match(await page.textContent(`${field} .latlon-error`), /^Start latitude: "47\.3x" is not a latitude/);
  assert.deepEqual((await page.evaluate(() => window.__unisatEditor.definition())).agent.start, clicked, 'a refused value changes nothing');
  await page.fill(`${field} input[data-part=lat]`, MARK.lat.toFixed(9));
  await page.fill(`${field} input[data-part=lon]`, `${MARK.lon.toFixed(9)} E`);
  assert.equal(await page.isVisible(`${field} .latlon-error`), false);
  const typed = (await page.evaluate(() => window.__unisatEditor.definition())).agent.start;
  assert.ok(dist(typed, here) <= 0.01, `typed ${typed}, expected ${here}`);
  assert.match(await page.textContent('[data-testid=latlon-agent-start-metres]'), /^x \d+(\.\d+)? m, y \d+(\.\d+)? m$/);
  // drawn on the square's pixel
  const marker = await page.getAttribute('[data-testid=agent-start] .marker', 'd');
  const [mx, my] = marker.match(/^M([-\d.e]+) ([-\d.e]+)/).slice(1).map(Number);
  const drawn = [box.x + mx, box.y + my + 9];
  assert.ok(dist(drawn, [mark.x, mark.y]) <= 2, `the typed start is drawn ${dist(drawn, [mark.x, mark.y]).toFixed(2)} px from the square`);
  await shot(page, 'new-mission-basemap');

  // Switched to metres: the same place as x, y.
  await page.selectOption('[data-testid=positions-mode]', 'metres');
  assert.ok(Math.abs(Number(await page.inputValue('[data-pointer="/agent/start/0"]')) - here[0]) < 0.01);
  await page.selectOption('[data-testid=positions-mode]', 'latlon');

  // Created: the mission's JSON holds the local metres (within 1 cm).
  await page.fill('[data-pointer="/name"]', 'typed lat/lon');
  await page.click('[data-testid=create-draft]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const id = (await env.server.api('GET', '/missions')).missions.at(-1).id;
  const def = await env.server.api('GET', `/missions/${id}/definition`);
  const stored = enuFrame(def.origin).toPlane(MARK.lat, MARK.lon);
  assert.ok(dist(def.agent.start, stored) <= 0.01, `stored start ${def.agent.start}, expected ${stored}`);
  assert.deepEqual(errors, []);
});

test('the editor: a Gaussian mean and a polygon typed as latitude and longitude', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  const area = { type: 'FeatureCollection', features: [
    { type: 'Feature', properties: { name: 'floor' }, geometry: { type: 'Polygon', coordinates: [[[8.52, 47.35], [8.56, 47.35], [8.56, 47.39], [8.52, 47.39], [8.52, 47.35]]] } },
    { type: 'Feature', properties: { name: 'seen' }, geometry: { type: 'Point', coordinates: [8.54, 47.37] } },
    { type: 'Feature', properties: { name: 'pond' }, geometry: { type: 'Polygon', coordinates: [[[8.53, 47.36], [8.535, 47.36], [8.535, 47.365], [8.53, 47.36]]] } }] };
  await page.evaluate((text) => window.__unisatEditor.importFile(new File([text], 'two.geojson')), JSON.stringify(area));
  await page.waitForFunction(() => window.__unisatEditor.plane() === 'mercator');
  assert.equal(await page.isVisible('[data-testid=geo-notice]'), false, 'no holes, no notice');
  const frame = enuFrame(await page.evaluate(() => window.__unisatEditor.origin()));
  const names = (await page.evaluate(() => window.__unisatEditor.clusters())).map((c) => c.name);
  const gi = names.indexOf('seen');
  const pi = names.indexOf('pond');
  await page.evaluate((i) => window.__unisatEditor.select(i), gi);
  const mean = '[data-testid=latlon-mean]';
  await page.fill(`${mean} input[data-part=lat]`, '47.371');
  await page.fill(`${mean} input[data-part=lon]`, '181');
  assert.match(await page.textContent(`${mean} .latlon-error`), /^Mean longitude: 181 is not a longitude \(-180 to 180°\)$/);
  await page.fill(`${mean} input[data-part=lon]`, '8.545');
  const g = (await page.evaluate(() => window.__unisatEditor.clusters()))[gi].spatial.mean;
  assert.ok(dist(g, frame.toPlane(47.371, 8.545)) <= 0.01, `mean ${g}`);

  await page.evaluate((i) => window.__unisatEditor.select(i), pi);
  const text = page.locator('[data-testid=cluster-editor] textarea.vertices');
  assert.match(await text.inputValue(), /^47\.36 8\.53; /);
  await text.fill('47.36 8.53; 47.36 8.536; 47.3655 8.536');
  await text.dispatchEvent('change');
  const vs = (await page.evaluate(() => window.__unisatEditor.clusters()))[pi].spatial.vertices;
  const want = [[47.36, 8.53], [47.36, 8.536], [47.3655, 8.536]].map(([a, b]) => frame.toPlane(a, b));
  assert.ok(vs.length === 3 && vs.every((v, k) => dist(v, want[k]) <= 0.01), `vertices ${JSON.stringify(vs)}`);
  await text.fill('47.36 8.53; 99 8.536; 47.3655 8.536');
  await text.dispatchEvent('change');
  assert.match(await page.textContent('[data-testid=cluster-editor] .vertices-error'), /^Vertices: vertex 2: 99 is not a latitude/);
  assert.equal((await page.evaluate(() => window.__unisatEditor.clusters()))[pi].spatial.vertices.length, 3, 'unchanged');

  // The search area's vertices typed as latitude and longitude (the workspace grows to hold them).
  const areaText = page.locator('[data-testid=search-area-vertices]');
  assert.match(await areaText.inputValue(), /^47\.35 8\.52; 47\.35 8\.56; 47\.39 8\.56; 47\.39 8\.52$/);
  const typed = [[47.35, 8.52], [47.35, 8.57], [47.395, 8.57], [47.39, 8.52]];
  await areaText.fill(typed.map(([a, b]) => `${a} ${b}`).join('; '));
  await areaText.dispatchEvent('change');
  const boundary = await page.evaluate(() => window.__unisatEditor.boundary());
  const wantArea = typed.map(([a, b]) => frame.toPlane(a, b));
  assert.ok(boundary.length === 4 && boundary.every((v, k) => dist(v, wantArea[k]) <= 0.01), `boundary ${JSON.stringify(boundary)}`);
  const ws = await page.evaluate(() => window.__unisatEditor.workspace());
  assert.ok(ws.width >= wantArea[1][0] - 1e-6 && ws.height >= wantArea[2][1] - 1e-6, `the workspace ${JSON.stringify(ws)} holds the area`);
  assert.equal(await page.locator('[data-testid=search-area]').getAttribute('data-vertices'), '4', 'drawn');
  // west of the origin: refused, naming the field and the vertex
  await areaText.fill('47.35 8.51; 47.35 8.57; 47.395 8.57');
  await areaText.dispatchEvent('change');
  assert.match(await page.textContent('.area-error'), /^Search-area vertices: vertex 1 lies west of the origin/);
  assert.deepEqual(await page.evaluate(() => window.__unisatEditor.boundary()), boundary, 'unchanged');
  assert.deepEqual(errors, []);
});

test('the editor on the Mercator map: a team\'s starts typed as lat/lon land on their squares, rings projected', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  // a search area holding both squares
  const area = { type: 'FeatureCollection', features: [
    { type: 'Feature', properties: { name: 'valley' }, geometry: { type: 'Polygon', coordinates: [[[8.51, 47.35], [8.578, 47.35], [8.578, 47.398], [8.51, 47.398], [8.51, 47.35]]] } },
    { type: 'Feature', properties: { name: 'seen' }, geometry: { type: 'Point', coordinates: [8.54, 47.37] } }] };
  await page.evaluate((text) => window.__unisatEditor.importFile(new File([text], 'valley.geojson')), JSON.stringify(area));
  await page.waitForFunction(() => window.__unisatEditor.plane() === 'mercator');
  const sel = '[data-testid=editor-map]';
  const squares = {};
  for (const colour of ['magenta', 'cyan']) {
    squares[colour] = await until(async () => {
      const r = await shotCentroid(page, sel, colour);
      return r.n >= 9 ? r : null;
    }, `the ${colour} square in the editor`);
  }
  const frame = enuFrame(await page.evaluate(() => window.__unisatEditor.origin()));
  await page.click('[data-testid=add-aircraft]');
  await page.keyboard.press('v');
  const box = await page.locator(sel).boundingBox();
  for (const [i, colour, place] of [[0, 'magenta', MARK], [1, 'cyan', FAR]]) {
    const field = `[data-testid=latlon-agents-${i}-start]`;
    await page.fill(`${field} input[data-part=lat]`, place.lat.toFixed(9));
    await page.fill(`${field} input[data-part=lon]`, place.lon.toFixed(9));
    const start = (await page.evaluate(() => window.__unisatEditor.definition())).agents[i].start;
    assert.ok(dist(start, frame.toPlane(place.lat, place.lon)) <= 0.01, `aircraft ${i + 1}'s start ${start}`);
    const g = `${sel} [data-role=agent][data-aircraft="${i}"]`;
    const d = await page.getAttribute(`${g} .marker`, 'd');
    const [mx, my] = d.match(/^M([-\d.e]+) ([-\d.e]+)/).slice(1).map(Number);
    const drawn = [box.x + mx, box.y + my + 9];
    const sq = [squares[colour].x, squares[colour].y];
    assert.ok(dist(drawn, sq) <= 2, `aircraft ${i + 1} drawn ${dist(drawn, sq).toFixed(2)} px from the ${colour} square`);
    // its sensor rings: outlines of projected points on this plane, not SVG circles
    assert.equal(await page.locator(`${g} circle`).count(), 0);
    assert.equal(await page.locator(`${g} path.ring`).count(), 2);
  }
  await shot(page, 'new-mission-team-basemap');
  assert.deepEqual(errors, []);
});

test('the editor: an origin typed (the tile set\'s corner) gives the Mercator map over the basemap; a bad latitude is refused; cleared, the metric map', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  const { scenarios } = await env.server.api('GET', '/scenarios');
  await page.evaluate((d) => window.__unisatEditor.load(d), scenarios.find((x) => x.name === 'base').definition);
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'metric');
  const before = await page.evaluate(() => window.__unisatEditor.definition());
  assert.equal('origin' in before, false);
  const type = async (part, text) => {
    await page.fill(`[data-testid=origin-${part}]`, text);
    await page.press(`[data-testid=origin-${part}]`, 'Enter');
  };
  const origin = () => page.evaluate(() => window.__unisatEditor.origin());
  const error = '[data-testid=origin-error]';

  // A bad latitude, before any origin: refused beside the field, nothing changes.
  await type('lat', '95');
  assert.equal(await page.isVisible(error), true);
  assert.match(await page.textContent(error), /^Origin latitude: 95 is not a latitude \(-90 to 90°\)\.$/);
  await type('lat', 'north');
  assert.match(await page.textContent(error), /^Origin latitude: "north" is not a latitude/);
  assert.equal(await origin(), null);
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'metric');

  // The tile set's south-west corner, typed: the Mercator plane with the basemap drawn.
  await type('lat', String(S));
  assert.equal(await page.isVisible(error), false);
  assert.equal(await origin(), null, 'no origin until the longitude too');
  await type('lon', String(W));
  await type('alt', '410');
  assert.deepEqual(await origin(), { lat: S, lon: W, alt: 410 });
  await page.waitForFunction(() => window.__unisatEditor.plane() === 'mercator');
  await until(async () => (await page.locator('[data-testid=editor-map] .basemap image').count()) > 0, 'basemap tiles in the editor');
  assert.equal(await page.isVisible('[data-testid=editor-basemap]'), true);
  assert.equal(await page.isVisible('[data-testid=positions-mode]'), true);
  assert.equal(await page.isVisible('[data-testid=latlon-agent-start]'), true, 'the start typed as lat/lon');
  // every local-metre position as it was
  const after = await page.evaluate(() => window.__unisatEditor.definition());
  assert.deepEqual(after.agent, before.agent);
  assert.deepEqual(after.clusters, before.clusters);
  assert.deepEqual(after.workspace, before.workspace);

  // A bad value with an origin: refused, the origin kept.
  await type('lat', '95');
  assert.match(await page.textContent(error), /^Origin latitude: 95 is not a latitude/);
  assert.deepEqual(await origin(), { lat: S, lon: W, alt: 410 });
  await type('lat', String(S));
  await type('alt', '200000');
  assert.match(await page.textContent(error), /^Origin altitude: "200000" is not an altitude/);
  assert.deepEqual(await origin(), { lat: S, lon: W, alt: 410 });
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'mercator');
  await type('alt', '410');
  assert.equal(await page.isVisible(error), false);

  // Created: the stored definition has the origin typed.
  await page.fill('[data-pointer="/name"]', 'typed origin');
  await page.click('[data-testid=create-draft]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const id = (await env.server.api('GET', '/missions')).missions.at(-1).id;
  const def = await env.server.api('GET', `/missions/${id}/definition`);
  assert.deepEqual(def.origin, { lat: S, lon: W, alt: 410 });

  // Loaded again, the fields show it; cleared, the metric view and no origin sent.
  await page.goto(`${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  await page.evaluate((d) => window.__unisatEditor.load(d), def);
  assert.equal(Number(await page.inputValue('[data-testid=origin-lat]')), S);
  assert.equal(Number(await page.inputValue('[data-testid=origin-lon]')), W);
  assert.equal(Number(await page.inputValue('[data-testid=origin-alt]')), 410);
  await page.waitForFunction(() => window.__unisatEditor.plane() === 'mercator');
  const loaded = await page.evaluate(() => window.__unisatEditor.definition());
  await page.click('[data-testid=origin-clear]');
  assert.equal(await origin(), null);
  assert.equal(await page.evaluate(() => window.__unisatEditor.plane()), 'metric');
  assert.equal(await page.locator('[data-testid=editor-map] .basemap image').count(), 0, 'no basemap without an origin');
  assert.equal(await page.isVisible('[data-pointer="/agent/start/0"]'), true, 'the start in metres again');
  assert.equal(await page.inputValue('[data-testid=origin-lat]'), '');
  assert.equal(await page.isVisible('[data-testid=positions-mode]'), false, 'no lat/lon choice without an origin');
  const cleared = await page.evaluate(() => window.__unisatEditor.definition());
  assert.equal('origin' in cleared, false);
  assert.deepEqual(cleared.agent, loaded.agent);
  assert.deepEqual(cleared.workspace, loaded.workspace);
  assert.deepEqual(errors, []);
});
