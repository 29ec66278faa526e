// The live view's Autopilots panel and the map's "link lost" notice, in a real browser, with
// the real bridge (server/mavlink/unisat-mavlink.mjs) and a simulated PX4 (server/mavlink/sim/autopilot.mjs)
// on a MAVLink link: a live team of two, one aircraft with a link. The panel shows the link
// up, the vehicle (autopilot, mode, armed) and no upload until the operator ticks "Autopilot
// follows the plan" (a PUT from the page); then the plan in force is uploaded and shown
// accepted. The link dropped: the panel says lost, the map says so, the legend marks the
// aircraft; back: up, and the plan uploaded again. A link given at run time in the panel's
// field is the board's.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { openPage, shot, stopProcess, until, withServerAndBrowser } from './harness.mjs';
import { enuFrame } from '../src/geo/enu.js';
import { SimAutopilot } from '../../server/mavlink/sim/autopilot.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ORIGIN = { lat: 47.3769, lon: 8.5417, alt: 408 };
const TEAM = [
  { name: 'alpha', start: [300, 400], speed: 10, headings: 12 },
  { name: 'bravo', start: [900, 850], speed: 10, headings: 12 },
];

let id;
let bridge;
let sim;
const env = withServerAndBrowser({}, async (server) => {
  const { scenarios } = await server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  for (const k of ['truth', 'random_start', 'random_clusters', 'agent']) delete def[k];
  Object.assign(def, { name: 'autopilots', source: 'live', duration: 100, origin: ORIGIN, agents: TEAM,
    autopilots: [{ agent: 'alpha', link: 'udpin://127.0.0.1:0', alt: 60 }] });
  ({ id } = await server.api('POST', '/missions', def));
  await server.api('POST', `/missions/${id}/start`);
  bridge = spawn(process.execPath, [join(here, '..', '..', 'server', 'mavlink', 'unisat-mavlink.mjs'), '--server', server.url, '--mission', id,
    '--link-timeout', '1', '--poll-ms', '100', '--upload-timeout-ms', '300'], { stdio: 'ignore' });
  const listening = await until(async () => (await server.api('GET', `/missions/${id}/autopilot`)).aircraft[0].bridge?.listening, 'the bridge listening');
  const home = enuFrame(ORIGIN).fromPlane(TEAM[0].start);
  sim = new SimAutopilot({ link: `udpout://127.0.0.1:${listening.split(':').at(-1)}`, lat: home.lat, lon: home.lon, altMsl: ORIGIN.alt, heartbeatMs: 200 });
  await sim.start();
  // A first tick: both aircraft scan (no detections: this test is about the panel), the plan of t=0.
  await server.api('POST', `/missions/${id}/scans`, { t: 0, scans: TEAM.map((a) => ({ agent: a.name, agent_pose: { x: a.start[0], y: a.start[1] } })) });
});
after(async () => {
  await sim?.stop();
  if (bridge) await stopProcess(bridge);
});

const rowState = (page, agent) => page.$eval(`[data-testid=autopilot-row][data-agent=${agent}]`, (r) => ({
  state: r.dataset.state,
  text: r.querySelector('[data-testid=autopilot-state]').textContent,
  vehicle: r.querySelector('[data-testid=autopilot-vehicle]')?.textContent ?? null,
  upload: r.querySelector('[data-testid=autopilot-upload]')?.dataset.state ?? null,
  uploadText: r.querySelector('[data-testid=autopilot-upload]')?.textContent ?? null,
  follow: r.querySelector('[data-testid=autopilot-follow]').checked,
  followDisabled: r.querySelector('[data-testid=autopilot-follow]').disabled,
}));

test('the Autopilots panel shows the link, the vehicle and the uploads; the operator turns "follow the plan" on; a lost link is on the map', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${id}`);
  await page.waitForSelector('[data-testid=autopilot-row][data-agent=alpha][data-state=up]');
  let alpha = await rowState(page, 'alpha');
  assert.equal(alpha.text, 'link up');
  assert.equal(alpha.vehicle, 'px4 · Mission · armed');
  assert.equal(alpha.follow, false);
  assert.match(alpha.uploadText, /no upload yet/);
  const bravo = await rowState(page, 'bravo');
  assert.equal(bravo.state, 'none');
  assert.equal(bravo.followDisabled, true, 'no link: nothing to follow');
  assert.equal(sim.uploads.length, 0, 'nothing uploaded before the switch');

  // The operator's switch: a PUT, then the plan in force goes up and shows accepted.
  const [req] = await Promise.all([
    page.waitForRequest((r) => r.method() === 'PUT' && new URL(r.url()).pathname === `/api/v1/missions/${id}/autopilot/alpha`),
    page.click('[data-testid=autopilot-row][data-agent=alpha] [data-testid=autopilot-follow]'),
  ]);
  assert.deepEqual(JSON.parse(req.postData()), { follow: true });
  await page.waitForSelector('[data-testid=autopilot-row][data-agent=alpha] [data-testid=autopilot-upload][data-state=accepted][data-planned-at="0"]');
  alpha = await rowState(page, 'alpha');
  assert.equal(alpha.follow, true);
  assert.match(alpha.uploadText, /^plan of t=0 accepted \(\d+ waypoints\)$/);
  assert.equal(sim.uploads.length, 1);
  assert.equal(await page.$eval('[data-testid=map-link-lost]', (n) => n.hidden), true);
  await shot(page, 'live-autopilot');

  // The link drops: lost in the panel, on the map and in the legend.
  sim.setLinkDown(true);
  await page.waitForSelector('[data-testid=autopilot-row][data-agent=alpha][data-state=lost]');
  await page.waitForSelector('[data-testid=map-link-lost]:not([hidden])');
  assert.equal(await page.textContent('[data-testid=map-link-lost]'), 'alpha: autopilot link lost, no plan uploaded');
  await until(() => page.$('[data-testid=legend-team] [data-agent=alpha] .legend-agent-link-lost'), 'the legend marks alpha');
  await shot(page, 'live-autopilot-lost');
  // Back: up again, the notice gone, the plan in force uploaded again.
  sim.setLinkDown(false);
  await page.waitForSelector('[data-testid=autopilot-row][data-agent=alpha][data-state=up]');
  await page.waitForSelector('[data-testid=map-link-lost][hidden]', { state: 'attached' });
  await until(() => sim.uploads.length === 2, 'the plan uploaded again');

  // A link given at run time: bravo gets one in the panel.
  await page.fill('[data-testid=autopilot-row][data-agent=bravo] [data-testid=autopilot-link-field]', 'udpin://127.0.0.1:0');
  const [put] = await Promise.all([
    page.waitForRequest((r) => r.method() === 'PUT' && new URL(r.url()).pathname === `/api/v1/missions/${id}/autopilot/bravo`),
    page.click('[data-testid=autopilot-row][data-agent=bravo] [data-testid=autopilot-link-set]'),
  ]);
  assert.deepEqual(JSON.parse(put.postData()), { link: 'udpin://127.0.0.1:0' });
  await page.waitForSelector('[data-testid=autopilot-row][data-agent=bravo][data-state=waiting]');
  const board = await env.server.api('GET', `/missions/${id}/autopilot`);
  assert.equal(board.aircraft[1].link, 'udpin://127.0.0.1:0');
  await until(async () => (await env.server.api('GET', `/missions/${id}/autopilot`)).aircraft[1].bridge?.listening, "the bridge opened bravo's link");
  assert.deepEqual(errors, []);
});
