// A team of aircraft on one belief in a real browser: a two-agent simulated mission's live
// and replay maps draw each aircraft at its tick position in its own colour (read back from
// the WebGL canvas), with its trail, and the legend names both; the plan download offers the
// team's aircraft and saves the chosen aircraft's plan file (agent=NAME); the New mission
// editor builds a team (an aircraft added, its start placed on the map, names given), shows
// the server's 422 about the second aircraft on that aircraft's field, and creates the
// mission with both aircraft as given; an area file moves every aircraft's start into its
// search area, and with the file's origin each aircraft's start is typed as lat/lon. A live
// team's aircraft that stops scanning is silent in the ticks and marked so in the legend.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { colourAt, openPage, shot, until, withServerAndBrowser } from './harness.mjs';
import { AGENT_COLORS } from '../src/view/colors.js';
import { enuFrame } from '../src/geo/enu.js';

const TEAM = [
  { name: 'alpha', start: [300, 400], speed: 10, headings: 12 },
  { name: 'bravo', start: [900, 850], speed: 10, headings: 12, sensor: { p_d: 0.9, r_in: 60, r_out: 150, sigma: 5, clutter_rate: 0.01 } },
];

let id;
const env = withServerAndBrowser({}, async (server) => {
  const { scenarios } = await server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  delete def.agent;
  Object.assign(def, {
    name: 'team of two', duration: 40, speed: 0, seed: 3, source: 'simulated', random_start: false,
    origin: { lat: 47.3, lon: 8.5, alt: 400 }, agents: TEAM,
  });
  const m = await server.api('POST', '/missions', def);
  id = m.id;
  await server.api('POST', `/missions/${id}/start`);
  await until(async () => (await server.api('GET', `/missions/${id}`)).state === 'finished', 'the team mission finished', 120000);
});

const near = (a, b, tol = 30) => a.every((v, k) => Math.abs(v - b[k]) <= tol);

// Every group but the aircraft off, so that a pixel at an aircraft is its marker's.
async function onlyAircraft(page) {
  for (const k of ['prior', 'particles', 'plan', 'tracks', 'detections', 'truth']) await page.evaluate((key) => window.__unisatView.setVisible(key, false), k);
}

// Each aircraft of `tick` drawn where the tick has it, in its colour; returns the colours read.
async function checkTeamDrawn(page, tick) {
  assert.equal(tick.agents.length, 2, 'the tick holds the team');
  const team = await until(async () => {
    const v = await page.evaluate(() => window.__unisatView.team());
    return v?.length === 2 && v.every((a, i) => a.at?.[0] === tick.agents[i].agent.x && a.at?.[1] === tick.agents[i].agent.y) ? v : null;
  }, `both aircraft at tick ${tick.t}'s positions`);
  const seen = [];
  for (let i = 0; i < 2; ++i) {
    assert.equal(team[i].name, TEAM[i].name);
    assert.deepEqual(team[i].color, AGENT_COLORS[i]);
    const at = await page.evaluate((p) => window.__unisatView.toScreen(p), [tick.agents[i].agent.x, tick.agents[i].agent.y]);
    const c = await until(async () => {
      const got = await colourAt(page, at);
      return near(got, AGENT_COLORS[i]) ? got : null;
    }, `${TEAM[i].name}'s colour ${AGENT_COLORS[i]} at its position ${at}`);
    seen.push(c);
  }
  assert.ok(!near(seen[0], seen[1], 60), `two different colours: ${seen[0]} and ${seen[1]}`);
  return team;
}

test('the live view draws each aircraft of a team at its tick position in its own colour, and the legend names them', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${id}`);
  await page.waitForFunction(() => window.__unisatView?.lastTick?.t === 39);
  const tick = await page.evaluate(() => window.__unisatView.lastTick);
  assert.deepEqual(tick.agents.map((a) => a.name), ['alpha', 'bravo']);
  await shot(page, 'live-team');
  await onlyAircraft(page);
  const team = await checkTeamDrawn(page, tick);
  // their trails: every tick seen (the stream's last tick and the stored ones loaded)
  await until(async () => (await page.evaluate(() => window.__unisatView.team())).every((a) => a.trail === 40), 'a 40-tick trail each');
  assert.equal((await page.evaluate(() => window.__unisatView.counts())).agents, 2);
  assert.ok(team.every((a) => a.trail > 1));

  // The legend: one row per aircraft, its name beside its colour.
  const rows = await page.$$eval('[data-testid=legend-team] [data-agent]', (rs) => rs.map((r) => ({
    name: r.dataset.agent, text: r.textContent, visible: r.offsetParent !== null, colour: getComputedStyle(r.querySelector('.swatch')).backgroundColor,
  })));
  assert.deepEqual(rows.map((r) => r.name), ['alpha', 'bravo']);
  assert.ok(rows.every((r, i) => r.visible && r.text === TEAM[i].name && r.colour === `rgb(${AGENT_COLORS[i].join(', ')})`), JSON.stringify(rows));

  // The plan download offers the team's aircraft, asks for the one chosen and saves its plan:
  // the .plan's waypoints are that aircraft's plan waypoints (the tick's, in local metres)
  // taken to latitude and longitude, and not the other aircraft's.
  assert.deepEqual(await page.$$eval('[data-testid=plan-agent] option', (os) => os.map((o) => o.value)), ['alpha', 'bravo']);
  const frame = enuFrame(await page.evaluate(() => window.__unisatView.origin()));
  const files = {};
  for (const [i, name] of [[1, 'bravo'], [0, 'alpha']]) {
    await page.selectOption('[data-testid=plan-agent]', name);
    const [req, download] = await Promise.all([
      page.waitForRequest((r) => new URL(r.url()).pathname === `/api/v1/missions/${id}/plan`),
      page.waitForEvent('download'),
      page.click('[data-testid=download-plan]'),
    ]);
    const q = new URL(req.url()).searchParams;
    assert.equal(q.get('agent'), name);
    assert.equal(q.get('format'), 'qgc');
    const res = await req.response();
    assert.equal(res.status(), 200, `the plan of ${name}: ${res.status()}`);
    assert.match(res.headers()['content-disposition'] ?? '', new RegExp(`filename="${id}-${name}\\.plan"`));
    assert.equal(download.suggestedFilename(), `${id}-${name}.plan`);
    const text = readFileSync(await download.path(), 'utf8');
    const plan = JSON.parse(text);
    assert.equal(plan.fileType, 'Plan');
    const items = plan.mission.items;
    const waypoints = tick.agents[i].plan.waypoints;
    assert.ok(waypoints.length > 0, `${name} has waypoints`);
    assert.equal(items.length, waypoints.length + 1, 'a takeoff and a waypoint per plan waypoint');
    waypoints.forEach((w, k) => {
      const g = frame.fromPlane(w);
      const [lat, lon] = items[k + 1].params.slice(4, 6);
      assert.ok(Math.abs(lat - g.lat) < 1e-7 && Math.abs(lon - g.lon) < 1e-7, `${name}'s waypoint ${k + 1}: ${lat}, ${lon} vs ${g.lat}, ${g.lon}`);
    });
    files[name] = text;
  }
  assert.notEqual(files.alpha, files.bravo, "the two aircraft's files differ");
  // an aircraft the mission does not have: the server's 422
  const bad = await fetch(`${env.server.url}/api/v1/missions/${id}/plan?format=qgc&agent=charlie`);
  assert.equal(bad.status, 422);
  assert.deepEqual(errors, []);
});

test('the replay draws the team of a stored tick', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${id}/replay`);
  await until(async () => (await page.evaluate(() => window.__unisatView?.replay?.state)), 'the replay status');
  await page.click('[data-action=play]'); // pause
  await until(async () => (await page.evaluate(() => window.__unisatView.replay.state)) === 'paused', 'paused');
  await page.fill('[data-testid=jump-tick]', '20');
  await page.press('[data-testid=jump-tick]', 'Enter');
  await until(async () => (await page.evaluate(() => window.__unisatView.t)) === 20, 'tick 20 shown');
  const stored = (await env.server.api('GET', `/missions/${id}/ticks?from=20&to=20`)).ticks.find((t) => t.t === 20);
  await onlyAircraft(page);
  const team = await checkTeamDrawn(page, stored);
  // the trails up to tick 20 (the stored ticks loaded): 21 positions each
  await until(async () => (await page.evaluate(() => window.__unisatView.team())).every((a) => a.trail === 21), 'a 21-tick trail each');
  assert.ok(team.length === 2);
  assert.deepEqual(await page.$$eval('[data-testid=legend-team] [data-agent]', (rs) => rs.map((r) => r.dataset.agent)), ['alpha', 'bravo']);
  await shot(page, 'replay-team');
  assert.deepEqual(errors, []);
});

test('a live team whose aircraft stops scanning: the tick says it is silent and the legend marks it', async () => {
  const { scenarios } = await env.server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  delete def.agent;
  delete def.truth;
  delete def.random_clusters;
  delete def.random_start;
  Object.assign(def, { name: 'live team', source: 'live', duration: 100, agents: TEAM });
  const m = await env.server.api('POST', '/missions', def);
  await env.server.api('POST', `/missions/${m.id}/start`);
  // Both aircraft scan up to t = 9, then only alpha: at t = 20 bravo has sent nothing for a
  // replanning interval (10 steps).
  // The scans of tick t from the team's first `n` aircraft, each at its start.
  const scan = (t, n) => env.server.api('POST', `/missions/${m.id}/scans`, {
    t, scans: TEAM.slice(0, n).map((a) => ({ agent: a.name, agent_pose: { x: a.start[0], y: a.start[1] }, detections: [] })),
  });
  for (let t = 0; t <= 20; ++t) await scan(t, t <= 9 ? 2 : 1);
  const ticks = await until(async () => {
    const got = (await env.server.api('GET', `/missions/${m.id}/ticks?from=10&to=20`)).ticks;
    return got.length === 11 ? got : null;
  }, 'ticks 10 to 20 stored');
  const at = (t) => ticks.find((k) => k.t === t);
  assert.deepEqual(at(10).agents.map((a) => a.silent), [false, false], 'bravo scanned at t = 9: still counted at 10');
  assert.deepEqual(at(20).agents.map((a) => a.silent), [false, true], 'bravo silent at the plan of t = 20');
  assert.equal(at(20).agents[1].scanned, false);

  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${m.id}`);
  await page.waitForFunction(() => window.__unisatView?.lastTick?.t === 20);
  const rows = await until(async () => {
    const r = await page.$$eval('[data-testid=legend-team] [data-agent]', (rs) => rs.map((x) => ({ name: x.dataset.agent, silent: x.dataset.silent, text: x.textContent })));
    return r.length === 2 && r[1].silent === 'true' ? r : null;
  }, 'bravo marked silent in the legend');
  assert.deepEqual(rows, [{ name: 'alpha', silent: 'false', text: 'alpha' }, { name: 'bravo', silent: 'true', text: 'bravo silent' }]);
  // bravo scans again: counted at the next plan (t = 30), and the legend drops the mark.
  for (let t = 21; t <= 30; ++t) await scan(t, 2);
  await until(async () => (await page.$eval('[data-testid=legend-team] [data-agent=bravo]', (x) => x.dataset.silent)) === 'false', 'bravo counted again');
  assert.deepEqual(errors, []);
});

test('the editor builds a team: an aircraft added and placed, a 422 on its field, then created with both', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  const editor = (fn, arg) => page.evaluate(fn, arg);
  const row = (i) => `[data-testid=aircraft][data-index="${i}"]`;
  assert.equal(await page.locator('[data-testid=aircraft]').count(), 1, 'one aircraft to begin with');
  // a Gaussian cluster to search for (pressed at its mean, its 2-sigma axis dragged out)
  await page.click('[data-tool=gaussian]');
  const [gx, gy] = await editor((p) => window.__unisatEditor.toScreen(p), [400, 500]);
  await page.mouse.move(gx, gy);
  await page.mouse.down();
  await page.mouse.move(gx + 60, gy, { steps: 6 });
  await page.mouse.up();
  assert.equal((await editor(() => window.__unisatEditor.clusters())).length, 1);
  let def = await editor(() => window.__unisatEditor.definition());
  assert.ok(def.agent && !def.agents, 'the one agent is sent as "agent"');

  // Aircraft 1 renamed; aircraft 2 added (the Agent tool is then its), placed by a click.
  await page.fill(`${row(0)} .ac-name`, 'lead');
  await page.click('[data-testid=add-aircraft]');
  assert.equal(await page.locator('[data-testid=aircraft]').count(), 2);
  assert.equal(await page.getAttribute('button[data-tool=agent]', 'aria-pressed'), 'true', 'the Agent tool places the new aircraft');
  assert.equal(await editor(() => window.__unisatEditor.activeAircraft()), 1);
  const [x, y] = await editor((p) => window.__unisatEditor.toScreen(p), [900, 700]);
  await page.mouse.click(x, y);
  await page.fill(`${row(1)} .ac-name`, 'wing');
  def = await editor(() => window.__unisatEditor.definition());
  assert.equal(def.agent, undefined);
  assert.deepEqual(def.agents.map((a) => a.name), ['lead', 'wing']);
  const placed = def.agents[1].start;
  assert.ok(Math.abs(placed[0] - 900) <= 3 && Math.abs(placed[1] - 700) <= 3, `placed at ${placed}`);
  assert.deepEqual(def.agents[0].start, [600, 600], 'the first aircraft keeps its start');
  // Both drawn on the map, each in its own colour and named.
  const marks = await page.$$eval('[data-testid=editor-map] [data-role=agent]', (gs) => gs.map((g) => ({
    i: g.dataset.aircraft, fill: getComputedStyle(g.querySelector('.marker')).fill, label: g.querySelector('text').textContent,
  })));
  assert.deepEqual(marks.map((m) => [m.i, m.label]), [['0', 'lead'], ['1', 'wing']]);
  assert.deepEqual(marks.map((m) => m.fill), AGENT_COLORS.slice(0, 2).map((c) => `rgb(${c.join(', ')})`));
  // A drag of the second aircraft's marker moves its start (the select tool).
  await page.click('button[data-tool=select]');
  const from = await editor((p) => window.__unisatEditor.toScreen(p), placed);
  const to = await editor((p) => window.__unisatEditor.toScreen(p), [950, 650]);
  await page.mouse.move(from[0], from[1] - 2);
  await page.mouse.down();
  await page.mouse.move(to[0], to[1] - 2, { steps: 8 });
  await page.mouse.up();
  def = await editor(() => window.__unisatEditor.definition());
  const moved = def.agents[1].start;
  assert.ok(Math.abs(moved[0] - 950) <= 3 && Math.abs(moved[1] - 650) <= 3, `dragged to ${moved}`);
  assert.equal(await page.inputValue(`${row(1)} [data-pointer="/agents/1/start/0"]`), String(moved[0]), 'the field follows the drag');

  // A speed the server refuses on the second aircraft: its 422 names /agents/1/speed and
  // shows on that aircraft's field; nothing is created.
  await page.fill('[data-pointer="/name"]', 'editor team');
  await page.fill('[data-pointer="/duration"]', '20');
  await page.fill('[data-pointer="/speed"]', '0');
  await page.fill(`${row(1)} [data-pointer="/agents/1/speed"]`, '-5');
  await page.click('[data-testid=create-draft]');
  const err = page.locator('.field-error[data-pointer="/agents/1/speed"]');
  await err.waitFor();
  assert.match(await err.textContent(), /finite number >= 0/);
  assert.equal(await page.evaluate(() => document.querySelector('.field-error[data-pointer="/agents/1/speed"]').closest('[data-testid=aircraft]')?.dataset.index), '1',
    'the error is in the second aircraft\'s row');
  const beside = await page.evaluate(() => {
    const a = document.querySelector('[data-pointer="/agents/1/speed"]:not(.field-error)').getBoundingClientRect();
    const m = document.querySelector('.field-error[data-pointer="/agents/1/speed"]').getBoundingClientRect();
    return Math.abs(m.top - a.top) < 80 && Math.abs(m.left - a.left) < 400;
  });
  assert.ok(beside, 'beside its field');
  assert.equal((await env.server.api('GET', '/missions')).missions.filter((m) => m.name === 'editor team').length, 0, 'nothing was created');
  await shot(page, 'new-mission-team');

  // Fixed: created with both aircraft as given.
  await page.fill(`${row(1)} [data-pointer="/agents/1/speed"]`, '12');
  assert.equal(await err.count(), 0, 'the error goes with the change');

  // The second aircraft gets a sensor of its own: ticked, its fields start from the mission's;
  // an r_out under its r_in is the server's 422 on that field; its rings on the map follow it.
  const sensorField = (k) => `${row(1)} [data-pointer="/agents/1/sensor/${k}"]`;
  assert.equal(await page.locator(sensorField('r_out')).isVisible(), false, 'no sensor fields until ticked');
  const ringsOf = (i) => editor((n) => [...document.querySelectorAll(`[data-testid=editor-map] [data-role=agent][data-aircraft="${n}"] circle`)]
    .map((c) => Number(c.getAttribute('r'))).filter((r) => r > 0).sort((a, b) => a - b), i);
  const ringsBefore = await ringsOf(1);
  await page.check(`${row(1)} .ac-own-sensor`);
  const mission = await editor(() => window.__unisatEditor.definition());
  for (const k of ['p_d', 'r_in', 'r_out', 'sigma', 'clutter_rate'])
    assert.equal(await page.inputValue(sensorField(k)), String(mission.sensor[k]), `${k} starts as the mission's`);
  await page.fill(sensorField('r_in'), '60');
  await page.fill(sensorField('r_out'), '50');
  await page.click('[data-testid=create-draft]');
  const sensorErr = page.locator('.field-error[data-pointer="/agents/1/sensor/r_out"]');
  await sensorErr.waitFor();
  assert.match(await sensorErr.textContent(), />= r_in/);
  await shot(page, 'new-mission-team-sensor');
  assert.equal(await page.evaluate(() => document.querySelector('.field-error[data-pointer="/agents/1/sensor/r_out"]').closest('[data-testid=aircraft]')?.dataset.index), '1');
  assert.equal((await env.server.api('GET', '/missions')).missions.filter((m) => m.name === 'editor team').length, 0, 'nothing was created');
  await page.fill(sensorField('r_out'), '150');
  assert.equal(await sensorErr.count(), 0, 'the error goes with the change');
  const ringsAfter = await ringsOf(1);
  const ratio = (r) => r[1] / r[0];
  assert.ok(Math.abs(ratio(ringsBefore) - mission.sensor.r_out / mission.sensor.r_in) < 1e-6, `the mission's rings ${ringsBefore}`);
  assert.ok(Math.abs(ratio(ringsAfter) - 150 / 60) < 1e-6, `the map draws its own sensor's rings: ${ringsAfter}`);
  assert.deepEqual(await ringsOf(0), ringsBefore, 'the first aircraft keeps the mission\'s');
  def = await editor(() => window.__unisatEditor.definition());
  assert.deepEqual(def.agents[1].sensor, { ...mission.sensor, r_in: 60, r_out: 150 });
  assert.equal(def.agents[0].sensor, undefined);
  await page.click('[data-testid=create-draft]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const m = (await env.server.api('GET', '/missions')).missions.find((x) => x.name === 'editor team');
  assert.ok(m, 'created');
  const stored = await env.server.api('GET', `/missions/${m.id}/definition`);
  assert.equal(stored.agent, undefined);
  assert.deepEqual(stored.agents.map((a) => ({ name: a.name, start: a.start, speed: a.speed })),
    [{ name: 'lead', start: [600, 600], speed: 10 }, { name: 'wing', start: moved, speed: 12 }]);
  assert.equal(stored.agents[0].sensor, undefined, 'the first flies the mission\'s sensor');
  assert.deepEqual([stored.agents[1].sensor.r_in, stored.agents[1].sensor.r_out], [60, 150], 'the second its own');

  // The draft's live view draws both at their starts before the first tick.
  await page.waitForFunction(() => window.__unisatView?.team?.()?.length === 2);
  await until(async () => {
    const t = await page.evaluate(() => window.__unisatView.team());
    return t.every((a, i) => JSON.stringify(a.at) === JSON.stringify(stored.agents[i].start));
  }, 'both aircraft at their starts');

  // The stored definition loads back into the editor as the same team.
  await page.goto(`${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined && document.querySelector('[data-testid=team-panel]'));
  await page.evaluate((d) => window.__unisatEditor.load(d), stored);
  assert.equal(await page.locator('[data-testid=aircraft]').count(), 2);
  def = await editor(() => window.__unisatEditor.definition());
  assert.deepEqual(def.agents.map((a) => [a.name, a.start, a.speed, a.headings]), stored.agents.map((a) => [a.name, a.start, a.speed, a.headings]));
  assert.equal(await page.isChecked(`${row(1)} .ac-own-sensor`), true, 'its own sensor, ticked');
  assert.equal(await page.inputValue(`${row(1)} [data-pointer="/agents/1/sensor/r_out"]`), '150');
  // Unticked, it flies the mission's sensor again.
  await page.uncheck(`${row(1)} .ac-own-sensor`);
  def = await editor(() => window.__unisatEditor.definition());
  assert.equal(def.agents[1].sensor, undefined);
  // Removing one leaves a team of one, sent as "agent" again once it has the default name.
  await page.click(`${row(0)} [data-action=remove-aircraft]`);
  assert.equal(await page.locator('[data-testid=aircraft]').count(), 1);
  await page.fill(`${row(0)} .ac-name`, 'uav1');
  def = await editor(() => window.__unisatEditor.definition());
  assert.deepEqual([def.agents, def.agent?.start, def.agent?.speed], [undefined, moved, 12], 'the one left is the second, sent as "agent"');
  assert.equal(await page.locator('[data-pointer="/agent/speed"]').inputValue(), '12');
  assert.deepEqual(errors, []);
});

// Inside the polygon vs (ray casting).
function inside([x, y], vs) {
  let c = false;
  for (let i = 0, j = vs.length - 1; i < vs.length; j = i++) {
    const [xi, yi] = vs[i];
    const [xj, yj] = vs[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) c = !c;
  }
  return c;
}

test('an area file moves every aircraft\'s start into its search area; each start is then typed as lat/lon', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  const editor = (fn, arg) => page.evaluate(fn, arg);
  // Two aircraft: the first at the default start, the second added 100 m east of it.
  await page.click('[data-testid=add-aircraft]');
  await page.click('button[data-tool=select]');
  let def = await editor(() => window.__unisatEditor.definition());
  assert.deepEqual(def.agents.map((a) => a.start), [[600, 600], [700, 600]]);
  // A triangle 3 km by 2 km whose hypotenuse leaves both starts outside it, and a point in it.
  const O = { lat: 47.3, lon: 8.5, alt: 0 };
  const f0 = enuFrame(O);
  const ll = (p) => {
    const g = f0.fromPlane(p);
    return [g.lon, g.lat];
  };
  const ring = [[0, 0], [3000, 0], [3000, 2000]].map(ll);
  const area = { type: 'FeatureCollection', features: [
    { type: 'Feature', properties: { name: 'block' }, geometry: { type: 'Polygon', coordinates: [[...ring, ring[0]]] } },
    { type: 'Feature', properties: { name: 'seen' }, geometry: { type: 'Point', coordinates: ll([2500, 300]) } }] };
  await editor((text) => window.__unisatEditor.importFile(new File([text], 'block.geojson')), JSON.stringify(area));
  await until(async () => (await editor(() => window.__unisatEditor.boundary()))?.length === 3, 'the search area from the file');
  const boundary = await editor(() => window.__unisatEditor.boundary());
  def = await editor(() => window.__unisatEditor.definition());
  const starts = def.agents.map((a) => a.start);
  assert.ok(starts.every((p) => inside(p, boundary)), `both starts inside the area: ${JSON.stringify(starts)} in ${JSON.stringify(boundary)}`);
  assert.ok(Math.hypot(starts[0][0] - starts[1][0], starts[0][1] - starts[1][1]) >= 49, 'side by side, not on one point');

  // The file set the origin: each aircraft's start is a latitude and longitude field.
  const origin = await editor(() => window.__unisatEditor.origin());
  const frame = enuFrame(origin);
  assert.equal(await page.inputValue('[data-testid=positions-mode]'), 'latlon');
  assert.equal(await page.isVisible('[data-pointer="/agents/1/start/0"]'), false, 'the metre fields give way');
  for (let i = 0; i < 2; ++i) {
    const field = `[data-testid=latlon-agents-${i}-start]`;
    assert.equal(await page.getAttribute(field, 'data-pointer'), `/agents/${i}/start`);
    const g = frame.fromPlane(starts[i]);
    assert.ok(Math.abs(Number(await page.inputValue(`${field} input[data-part=lat]`)) - g.lat) < 1e-6, `aircraft ${i + 1}'s latitude`);
    assert.ok(Math.abs(Number(await page.inputValue(`${field} input[data-part=lon]`)) - g.lon) < 1e-6, `aircraft ${i + 1}'s longitude`);
  }
  // The second aircraft's start typed: its local metres within 1 cm, drawn there on the map.
  const want = [2500, 500];
  const g = frame.fromPlane(want);
  const field = '[data-testid=latlon-agents-1-start]';
  await page.fill(`${field} input[data-part=lat]`, '95');
  assert.match(await page.textContent(`${field} .latlon-error`), /^Start latitude: 95 is not a latitude/);
  await page.fill(`${field} input[data-part=lat]`, g.lat.toFixed(9));
  await page.fill(`${field} input[data-part=lon]`, g.lon.toFixed(9));
  assert.equal(await page.isVisible(`${field} .latlon-error`), false);
  def = await editor(() => window.__unisatEditor.definition());
  const typed = def.agents[1].start;
  assert.ok(Math.hypot(typed[0] - want[0], typed[1] - want[1]) <= 0.01, `typed ${typed}`);
  assert.deepEqual(def.agents[0].start, starts[0], 'the first aircraft stays');
  const box = await page.locator('[data-testid=editor-map]').boundingBox();
  const d = await page.getAttribute('[data-testid=editor-map] [data-role=agent][data-aircraft="1"] .marker', 'd');
  const [mx, my] = d.match(/^M([-\d.e]+) ([-\d.e]+)/).slice(1).map(Number);
  const at = await editor((p) => window.__unisatEditor.toScreen(p), want);
  assert.ok(Math.hypot(box.x + mx - at[0], box.y + my + 9 - at[1]) <= 1, 'the typed start drawn at its place');
  // Renamed back to a team of one's name, the field's pointer and test id follow.
  await page.click('[data-testid=aircraft][data-index="1"] [data-action=remove-aircraft]');
  await page.fill('[data-testid=aircraft][data-index="0"] .ac-name', 'uav1');
  assert.equal(await page.getAttribute('[data-testid=latlon-agent-start]', 'data-pointer'), '/agent/start');
  await page.fill('[data-testid=aircraft][data-index="0"] .ac-name', 'lead');
  assert.equal(await page.getAttribute('[data-testid=latlon-agents-0-start]', 'data-pointer'), '/agents/0/start');
  await page.click('[data-testid=add-aircraft]');
  await page.click('button[data-tool=select]');

  // Created: the server takes both starts (no 422 for /agents/I/start).
  await page.fill('[data-pointer="/name"]', 'team from a file');
  await page.click('[data-testid=create-draft]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const m = (await env.server.api('GET', '/missions')).missions.find((x) => x.name === 'team from a file');
  assert.ok(m, 'created');
  const stored = await env.server.api('GET', `/missions/${m.id}/definition`);
  assert.equal(stored.agents.length, 2);
  assert.ok(stored.agents.every((a) => inside(a.start, stored.workspace.boundary)), JSON.stringify(stored.agents.map((a) => a.start)));
  assert.deepEqual(errors, []);
});
