// The offline basemap in a real browser: a server with `--basemap` (an MBTiles file made here
// with GDAL from a generated raster that has a magenta square at a known latitude and
// longitude) draws its tiles under a mission with an origin; the live agent placed at that
// latitude and longitude lands on the square's pixel within 2 px; the lat/lon readout reads
// back a clicked point; the legend switches between the basemap and the metric grid.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPage, shot, until, withServerAndBrowser } from './harness.mjs';
import { enuFrame } from '../src/geo/enu.js';

// The raster: 512 x 512 pixels over 8.50..8.58 E, 47.34..47.40 N (EPSG:4326), a magenta
// square of 9 x 9 pixels centred on pixel (256, 192).
const W = 8.50, E = 8.58, S = 47.34, N = 47.40, PX = 512;
const MARK = { lon: W + (256 + 0.5) * ((E - W) / PX), lat: N - (192 + 0.5) * ((N - S) / PX) };
const dir = mkdtempSync(join(tmpdir(), 'unisat-basemap-'));
const mbtiles = join(dir, 'valley.mbtiles');
{
  const head = Buffer.from(`P6 ${PX} ${PX} 255\n`);
  const px = Buffer.alloc(PX * PX * 3);
  for (let y = 0; y < PX; ++y) {
    for (let x = 0; x < PX; ++x) {
      const i = (y * PX + x) * 3;
      const mark = Math.abs(x - 256) <= 4 && Math.abs(y - 192) <= 4;
      const line = x % 64 === 0 || y % 64 === 0;
      px[i] = mark ? 255 : line ? 120 : 205;
      px[i + 1] = mark ? 0 : line ? 140 : 222;
      px[i + 2] = mark ? 255 : line ? 120 : 200;
    }
  }
  writeFileSync(join(dir, 'valley.ppm'), Buffer.concat([head, px]));
  execFileSync('/usr/bin/gdal_translate', ['-q', '-of', 'MBTILES', '-a_srs', 'EPSG:4326', '-a_ullr', `${W}`, `${N}`, `${E}`, `${S}`,
    '-co', 'TILE_FORMAT=PNG', '-co', 'NAME=Test valley', join(dir, 'valley.ppm'), mbtiles]);
  execFileSync('/usr/bin/gdaladdo', ['-q', '-r', 'average', mbtiles, '2', '4', '8']);
}

const env = withServerAndBrowser({ args: ['--basemap', mbtiles] });

// The centroid (canvas pixels) of the magenta pixels of the map's WebGL canvas, and their count.
function magenta(page) {
  return page.$eval('[data-testid=map] canvas', (canvas) => {
    const c = document.createElement('canvas');
    c.width = canvas.width;
    c.height = canvas.height;
    const g = c.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0, sx = 0, sy = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] > 180 && d[i + 1] < 90 && d[i + 2] > 180) {
        const p = i / 4;
        sx += p % c.width;
        sy += Math.floor(p / c.width);
        n += 1;
      }
    }
    const r = canvas.getBoundingClientRect();
    return { n, x: r.left + (sx / n + 0.5) * (r.width / c.width), y: r.top + (sy / n + 0.5) * (r.height / c.height), drawn: d.length / 4 };
  });
}

test('the basemap is drawn under a mission with an origin, and the agent lands on its place within 2 px', async () => {
  const { basemaps } = await env.server.api('GET', '/basemaps');
  assert.equal(basemaps.length, 1);
  assert.equal(basemaps[0].name, 'Test valley');

  // A live mission whose origin is the raster's south-west corner; the agent is put at MARK.
  const origin = { lat: S, lon: W, alt: 0 };
  const frame = enuFrame(origin);
  const at = frame.toPlane(MARK.lat, MARK.lon);
  const { scenarios } = await env.server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  Object.assign(def, { source: 'live', name: 'over the valley', origin, workspace: { width: 6100, height: 6700 }, duration: 50 });
  delete def.truth;
  delete def.random_clusters;
  delete def.random_start;
  def.agent = { ...def.agent, start: at };
  const m = await env.server.api('POST', '/missions', def);
  await env.server.api('POST', `/missions/${m.id}/start`);
  await env.server.api('POST', `/missions/${m.id}/scans`, { t: 0, agent: { x: at[0], y: at[1] }, detections: [] });

  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${m.id}`);
  await page.waitForFunction(() => window.__unisatView?.basemap() === 'valley' && window.__unisatView.t === 0);
  // The legend switched the grid off for the basemap.
  assert.equal(await page.isChecked('[data-testid=legend] input[data-layer=basemap]'), true);
  assert.equal(await page.isChecked('[data-testid=legend] input[data-layer=grid]'), false);
  assert.match(await page.textContent('[data-testid=legend] [data-group=basemap]'), /Basemap: Test valley/);

  // Only the basemap: where its tiles put the square.
  for (const k of ['prior', 'particles', 'plan', 'agent', 'tracks', 'detections', 'truth']) await page.evaluate((key) => window.__unisatView.setVisible(key, false), k);
  const mark = await until(async () => {
    const r = await magenta(page);
    return r.n >= 9 ? r : null;
  }, 'the basemap tiles with the square');
  await shot(page, 'live-basemap');
  const agent = await page.evaluate((p) => window.__unisatView.toScreen(p), at);
  const off = Math.hypot(agent[0] - mark.x, agent[1] - mark.y);
  assert.ok(off <= 2, `the agent at ${agent} and the square at ${mark.x.toFixed(2)},${mark.y.toFixed(2)} are ${off.toFixed(2)} px apart`);
  console.log(`agent vs the tile set's place: ${off.toFixed(2)} px (${mark.n} magenta pixels)`);

  // The agent drawn there: its dot covers the square's centre.
  await page.evaluate(() => window.__unisatView.setVisible('agent', true));
  await until(async () => (await magenta(page)).n < mark.n, 'the agent dot over the square');

  // The readout reads back a clicked point (the square's centre) to within a pixel's metres.
  await page.mouse.click(mark.x, mark.y);
  const readout = page.locator('[data-testid=latlon-readout]');
  const lat = Number(await readout.getAttribute('data-lat'));
  const lon = Number(await readout.getAttribute('data-lon'));
  const mPerPx = await page.evaluate(([a, b]) => {
    const p = window.__unisatView.toScreen(a);
    const q = window.__unisatView.toScreen(b);
    return 100 / Math.hypot(q[0] - p[0], q[1] - p[1]);
  }, [[0, 0], [100, 0]]);
  const back = frame.toPlane(lat, lon);
  assert.ok(Math.hypot(back[0] - at[0], back[1] - at[1]) <= 2 * mPerPx, `readout ${lat}, ${lon} (${mPerPx.toFixed(2)} m/px)`);
  assert.match(await readout.textContent(), /^47\.\d{6}° N, 8\.\d{6}° E$/);
  assert.match(await page.textContent('.map-scale .text'), /° N, .*° E/);

  // The switch: the grid back, the basemap off.
  await page.uncheck('[data-testid=legend] input[data-layer=basemap]');
  await page.check('[data-testid=legend] input[data-layer=grid]');
  await page.evaluate(() => window.__unisatView.setVisible('agent', false));
  await until(async () => (await magenta(page)).n === 0, 'no basemap');
  assert.ok((await page.evaluate(() => window.__unisatView.base().grid)) > 0, 'the grid is drawn');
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
  assert.equal(await page.isVisible('[data-testid=legend] [data-group=basemap]'), false);
  assert.doesNotMatch(await page.textContent('.map-scale .text'), /°/);
  assert.deepEqual(errors, []);
});

test('the editor draws the basemap once a file sets the origin, and reads out latitude and longitude', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  assert.equal(await page.locator('[data-testid=editor-map] .basemap image').count(), 0, 'no origin, no basemap');
  const area = { type: 'Feature', properties: { name: 'valley floor' },
    geometry: { type: 'Polygon', coordinates: [[[8.52, 47.35], [8.56, 47.35], [8.56, 47.39], [8.52, 47.39], [8.52, 47.35]]] } };
  await page.evaluate((text) => window.__unisatEditor.importFile(new File([text], 'valley.geojson')), JSON.stringify(area));
  await until(async () => (await page.locator('[data-testid=editor-map] .basemap image').count()) > 0, 'basemap tiles in the editor');
  assert.equal(await page.isVisible('[data-testid=editor-basemap]'), true);
  const box = await page.locator('[data-testid=editor-map]').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  assert.match(await page.textContent('[data-testid=cursor-readout]'), /m · 47\.\d{6}° N, 8\.\d{6}° E$/);
  assert.match(await page.textContent('[data-testid=scale-latlon]'), /^47\.\d{6}° N, 8\.\d{6}° E$/);
  await shot(page, 'new-mission-basemap');
  await page.click('[data-testid=editor-basemap]');
  assert.equal(await page.locator('[data-testid=editor-map] .basemap image').count(), 0, 'switched off');
  assert.deepEqual(errors, []);
});
