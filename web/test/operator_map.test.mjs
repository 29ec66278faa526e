// The operator's map in a real browser: areas from the files operators have (a KML and a GPX
// file dropped on the New mission screen create the search area and clusters they hold, with
// the origin set from the file; a bad file shows its error and nothing is created), and the
// live view's "Download plan" (a QGroundControl .plan and a QGC WPL 110 file of the plan in
// force).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { openPage, shot, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser();

// Near Zurich, lon/lat: a search block (counter-clockwise), a smaller area in it, two points.
const BLOCK = [[8.540, 47.370], [8.556, 47.371], [8.552, 47.382], [8.541, 47.380]];
const INNER = [[8.544, 47.373], [8.548, 47.373], [8.546, 47.376]];
const POINTS = [['Last seen', [8.547, 47.377]], ['Car', [8.550, 47.374]]];

const kmlRing = (ring) => [...ring, ring[0]].map(([lon, lat]) => `${lon},${lat},0`).join(' ');
const KML = `<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document><name>search</name>
  <Placemark><name>Search block</name><Polygon><outerBoundaryIs><LinearRing><coordinates>${kmlRing(BLOCK)}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
  <Placemark><name>Creek bed</name><Polygon><outerBoundaryIs><LinearRing><coordinates>${kmlRing(INNER)}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
  ${POINTS.map(([n, [lon, lat]]) => `<Placemark><name>${n}</name><Point><coordinates>${lon},${lat},0</coordinates></Point></Placemark>`).join('\n  ')}
</Document></kml>`;
const GPX = `<?xml version="1.0" encoding="UTF-8"?>
<gpx version="1.1" creator="test" xmlns="http://www.topografix.com/GPX/1/1">
  ${POINTS.map(([n, [lon, lat]]) => `<wpt lat="${lat}" lon="${lon}"><name>${n}</name></wpt>`).join('\n  ')}
  <trk><name>Creek bed</name><trkseg>${[...INNER, INNER[0]].map(([lon, lat]) => `<trkpt lat="${lat}" lon="${lon}"></trkpt>`).join('')}</trkseg></trk>
  <trk><name>Walk in</name><trkseg><trkpt lat="47.369" lon="8.541"></trkpt><trkpt lat="47.372" lon="8.545"></trkpt></trkseg></trk>
</gpx>`;

async function dropFile(page, name, text) {
  const dt = await page.evaluateHandle(([n, t]) => {
    const d = new DataTransfer();
    d.items.add(new File([t], n, { type: 'application/octet-stream' }));
    return d;
  }, [name, text]);
  await page.dispatchEvent('.new-mission', 'dragover', { dataTransfer: dt });
  await page.dispatchEvent('.new-mission', 'drop', { dataTransfer: dt });
}

async function openEditor() {
  const opened = await openPage(env.browser, `${env.server.url}/#/new`);
  await opened.page.waitForFunction(() => window.__unisatEditor !== undefined);
  return opened;
}

// Every expected [lon, lat] has a position of `ring` within 1e-7 degree (about 1 cm).
function sameRing(ring, expected) {
  return expected.every(([lon, lat]) => ring.some(([x, y]) => Math.abs(x - lon) < 1e-7 && Math.abs(y - lat) < 1e-7));
}

async function createDraft(page) {
  const before = (await env.server.api('GET', '/missions')).missions.length;
  await page.click('[data-testid=create-draft]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const all = (await env.server.api('GET', '/missions')).missions;
  assert.equal(all.length, before + 1);
  return all.at(-1).id;
}

test('a KML file dropped on the editor makes the search area and clusters it holds', async () => {
  const { page, errors } = await openEditor();
  assert.equal(await page.evaluate(() => window.__unisatEditor.origin()), null);
  await dropFile(page, 'search.kml', KML);
  await page.waitForFunction(() => document.querySelector('.new-mission')?.dataset.imported === 'search.kml');
  const origin = await page.evaluate(() => window.__unisatEditor.origin());
  assert.ok(Math.abs(origin.lat - 47.370) < 1e-3 && Math.abs(origin.lon - 8.540) < 1e-3, `origin at the block's south-west corner: ${JSON.stringify(origin)}`);
  const boundary = await page.evaluate(() => window.__unisatEditor.boundary());
  assert.equal(boundary.length, 4);
  assert.ok(boundary.every(([x, y]) => x >= 0 && y >= 0));
  const clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.deepEqual(clusters.map((c) => [c.name, c.spatial.type]),
    [['Creek bed', 'uniform_polygon'], ['Last seen', 'gaussian'], ['Car', 'gaussian']]);
  assert.match(await page.textContent('[data-testid=geo-origin]'), /Origin 47\.3/);
  await shot(page, 'new-mission-from-kml');

  // Created as it is, the server's GeoJSON gives the file's places back (to ~1 cm).
  const id = await createDraft(page);
  const fc = await env.server.api('GET', `/missions/${id}/tracks?format=geojson`);
  const area = fc.features.find((f) => f.properties.role === 'search_area');
  assert.ok(sameRing(area.geometry.coordinates[0], BLOCK), `search area ${JSON.stringify(area.geometry.coordinates[0])}`);
  const cl = fc.features.filter((f) => f.properties.role === 'cluster');
  const inner = cl.find((f) => f.properties.name === 'Creek bed');
  assert.ok(sameRing(inner.geometry.coordinates[0], INNER), 'the inner polygon');
  const def = await env.server.api('GET', `/missions/${id}/definition`);
  for (const [name, [lon, lat]] of POINTS) {
    const c = def.clusters.find((x) => x.name === name);
    assert.ok(c, name);
    // the mean in metres east and north of the origin: ~75 km per degree of longitude, ~111 km per degree of latitude here
    assert.ok(Math.abs(c.spatial.mean[0] - (lon - def.origin.lon) * 75400) < 60, `${name} east ${c.spatial.mean[0]}`);
    assert.ok(Math.abs(c.spatial.mean[1] - (lat - def.origin.lat) * 111200) < 60, `${name} north ${c.spatial.mean[1]}`);
  }
  assert.deepEqual(errors, []);
});

test('a GPX file dropped on the editor makes clusters of its closed track and waypoints', async () => {
  const { page, errors } = await openEditor();
  await page.selectOption('[data-testid=geo-polygons]', 'clusters');
  await dropFile(page, 'walk.gpx', GPX);
  await page.waitForFunction(() => document.querySelector('.new-mission')?.dataset.imported === 'walk.gpx');
  assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, 'no search area: polygons are clusters');
  const clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.deepEqual(clusters.map((c) => [c.name, c.spatial.type]),
    [['Creek bed', 'uniform_polygon'], ['Last seen', 'gaussian'], ['Car', 'gaussian']]);
  assert.match(await page.textContent('.status-line'), /1 open line left out/);
  const id = await createDraft(page);
  const fc = await env.server.api('GET', `/missions/${id}/tracks?format=geojson`);
  const inner = fc.features.find((f) => f.properties.role === 'cluster' && f.properties.name === 'Creek bed');
  assert.ok(sameRing(inner.geometry.coordinates[0], INNER), `the closed track ${JSON.stringify(inner.geometry.coordinates[0])}`);
  assert.deepEqual(errors, []);
});

test('a bad file shows what is wrong with it and changes nothing', async () => {
  const { page, errors } = await openEditor();
  const missions = (await env.server.api('GET', '/missions')).missions.length;
  const cases = [
    ['broken.kml', '<kml><Document><Placemark>', /broken\.kml: not well-formed XML/],
    ['notes.txt', 'hello', /notes\.txt: not a GeoJSON, KML or GPX file/],
    ['path.gpx', '<gpx xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg><trkpt lat="47.3" lon="8.5"/><trkpt lat="47.31" lon="8.51"/></trkseg></trk></gpx>', /path\.gpx: holds no polygon, closed track or point \(1 open line/],
    ['far.geojson', JSON.stringify({ type: 'Polygon', coordinates: [[[8.5, 47.3], [9.9, 47.3], [9.9, 48.4], [8.5, 47.3]]] }), /far\.geojson: area 1 is more than 100 km/],
    ['bad.geojson', '{"type": "Polygon", "coordinates": [[[8.5, 95], [8.6, 47], [8.55, 47.1], [8.5, 95]]]}', /bad\.geojson: feature 1: \[8\.5, 95\] is not a longitude/],
  ];
  for (const [name, text, want] of cases) {
    await dropFile(page, name, text);
    await until(async () => want.test(await page.textContent('[data-testid=form-error]')), `the error of ${name}`, 5000);
    assert.equal(await page.evaluate(() => window.__unisatEditor.origin()), null, `${name}: no origin set`);
    assert.equal(await page.evaluate(() => window.__unisatEditor.clusters().length), 0, `${name}: no cluster`);
    assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, `${name}: no search area`);
  }
  await shot(page, 'new-mission-bad-file');
  assert.equal((await env.server.api('GET', '/missions')).missions.length, missions, 'nothing created');
  assert.deepEqual(errors, []);
});

test('the live view downloads the plan in force as a .plan and a WPL file', async () => {
  const { scenarios } = await env.server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  Object.assign(def, { duration: 20, speed: 0, seed: 4, name: 'plan file', source: 'simulated', origin: { lat: 47.3769, lon: 8.5417, alt: 20 } });
  const m = await env.server.api('POST', '/missions', def);
  await env.server.api('POST', `/missions/${m.id}/start`);
  await until(async () => (await env.server.api('GET', `/missions/${m.id}`)).state === 'finished', 'finished', 60000);
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${m.id}`);
  const button = page.locator('[data-testid=download-plan]');
  await button.waitFor({ state: 'visible' });
  assert.equal(await page.inputValue('[data-testid=plan-alt]'), '20', "the origin's alt to begin with");
  await page.fill('[data-testid=plan-alt]', '60');
  const [qgc] = await Promise.all([page.waitForEvent('download'), button.click()]);
  assert.equal(qgc.suggestedFilename(), `${m.id}.plan`);
  const plan = JSON.parse(readFileSync(await qgc.path(), 'utf8'));
  assert.equal(plan.fileType, 'Plan');
  const items = plan.mission.items;
  const view = await env.server.api('GET', `/missions/${m.id}/plan`);
  assert.equal(items.length, view.plan.waypoints.length + 1);
  assert.equal(items[0].command, 22);
  assert.ok(items.slice(1).every((it) => it.command === 16 && it.frame === 3 && it.params[6] === 60));

  await page.selectOption('[data-testid=plan-format]', 'wpl');
  const [wpl] = await Promise.all([page.waitForEvent('download'), button.click()]);
  assert.equal(wpl.suggestedFilename(), `${m.id}.waypoints`);
  const lines = readFileSync(await wpl.path(), 'utf8').trimEnd().split('\r\n');
  assert.equal(lines[0], 'QGC WPL 110');
  assert.equal(lines.length, items.length + 2);
  assert.ok(lines.slice(1).every((l) => l.split('\t').length === 12));

  // A mission without an origin has no such button.
  const plain = structuredClone(def);
  delete plain.origin;
  const p = await env.server.api('POST', '/missions', { ...plain, name: 'no origin' });
  await page.goto(`${env.server.url}/#/missions/${p.id}`);
  await page.waitForSelector('[data-testid=mission-state]');
  await until(async () => (await page.textContent('[data-testid=mission-state]')) === 'draft', 'loaded');
  await page.waitForTimeout(300);
  assert.equal(await button.isVisible(), false);
  assert.deepEqual(errors, []);
});
