// The operator's path in a real browser: define a mission on the map (draw a Gaussian
// cluster, set its cardinality), get the server's field error beside the field, create and
// start it, see the agent, tracks and particle clouds drawn live, pause and resume.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { drawnPixels, openPage, shot, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser();

async function drag(page, from, to) {
  const a = await page.evaluate((p) => window.__unisatEditor.toScreen(p), from);
  const b = await page.evaluate((p) => window.__unisatEditor.toScreen(p), to);
  await page.mouse.move(a[0], a[1]);
  await page.mouse.down();
  await page.mouse.move(b[0], b[1], { steps: 10 });
  await page.mouse.up();
}

test('a mission drawn on the map is refused with a field error, then created, started and drawn live', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForSelector('[data-testid=editor-map]');
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  await shot(page, 'new-mission-empty');

  // A Gaussian cluster: pressed at its mean (400, 500), dragged 120 m east (its 2-sigma axis).
  const before = await page.evaluate(() => window.__unisatEditor.clusters().length);
  await page.click('[data-tool=gaussian]');
  await drag(page, [400, 500], [520, 500]);
  const clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.equal(clusters.length, before + 1, 'one more cluster');
  const c = clusters.at(-1);
  assert.equal(c.spatial.type, 'gaussian');
  assert.ok(Math.abs(c.spatial.mean[0] - 400) < 5 && Math.abs(c.spatial.mean[1] - 500) < 5, `mean ${c.spatial.mean}`);
  assert.ok(Math.abs(Math.sqrt(c.spatial.cov[0][0]) - 60) < 6, `sigma_x of a 120 m 2-sigma axis: cov ${JSON.stringify(c.spatial.cov)}`);
  assert.equal(c.spatial.cov[0][1], c.spatial.cov[1][0], 'symmetric');
  assert.equal(await page.locator('[data-testid=cluster]').count(), before + 1, 'drawn on the map');

  // Its cardinality: the Poisson preset, then the bar of n = 2 dragged to the top.
  await page.click('[data-preset=poisson]');
  const column = page.locator('.card-col[data-n="2"]');
  const box = await column.boundingBox();
  assert.ok(box, 'the bar of n = 2 is shown');
  await page.mouse.move(box.x + box.width / 2, box.y + box.height - 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2, box.y + 1, { steps: 10 });
  await page.mouse.up();
  const pmf = (await page.evaluate(() => window.__unisatEditor.clusters())).at(-1).cardinality;
  const sum = pmf.reduce((a, b) => a + b, 0);
  assert.ok(Math.abs(sum - 1) < 1e-6, `normalised as edited: sum ${sum}`);
  assert.equal(pmf.indexOf(Math.max(...pmf)), 2, `n = 2 is the most likely now: ${pmf}`);
  const expected = pmf.reduce((a, p, n) => a + n * p, 0);
  const shown = parseFloat((await page.textContent('[data-testid=card-expected]')).replace(/[^0-9.]+/, ''));
  assert.ok(Math.abs(shown - expected) < 0.01, `E[n] shown ${shown}, computed ${expected}`);

  // An invalid P_D: the server's 422 names /sensor/p_d and the page shows it beside the field.
  await page.fill('[data-pointer="/name"]', 'browser test: drawn');
  await page.fill('[data-pointer="/duration"]', '400');
  await page.fill('[data-pointer="/speed"]', '5');
  await page.fill('[data-pointer="/sensor/p_d"]', '1.5');
  await page.click('[data-testid=create-start]');
  const err = page.locator('.field-error[data-pointer="/sensor/p_d"]');
  await err.waitFor();
  assert.match(await err.textContent(), /p_d/);
  const near = await page.evaluate(() => {
    const input = document.querySelector('[data-pointer="/sensor/p_d"]:not(.field-error)').getBoundingClientRect();
    const msg = document.querySelector('.field-error[data-pointer="/sensor/p_d"]').getBoundingClientRect();
    return Math.abs(msg.top - input.top) < 80 && Math.abs(msg.left - input.left) < 400;
  });
  assert.ok(near, 'the error is beside its field');
  assert.equal((await env.server.api('GET', '/missions')).missions.length, 0, 'nothing was created');
  await shot(page, 'new-mission');

  await page.fill('[data-pointer="/sensor/p_d"]', '0.9');
  await page.click('[data-testid=create-start]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const [mission] = (await env.server.api('GET', '/missions')).missions;
  assert.equal(mission.name, 'browser test: drawn');
  const def = await env.server.api('GET', `/missions/${mission.id}/definition`);
  assert.deepEqual(def.clusters.at(-1).cardinality, pmf, 'the drawn cardinality was sent');
  assert.equal(def.sensor.p_d, 0.9);

  // Live: ticks arrive; particles, tracks, candidates and the agent trail are drawn.
  await page.waitForFunction(() => window.__unisatView !== undefined);
  // Each kind drawn at some point (particle clouds shrink to nothing once every object is found).
  const most = {};
  await until(async () => {
    const k = await page.evaluate(() => window.__unisatView.counts());
    for (const [key, v] of Object.entries(k)) most[key] = Math.max(most[key] ?? 0, v);
    return most.particles > 0 && most.tracks > 0 && most.candidates >= 13 && most.trail > 2 && most.truth > 0;
  }, 'particles, tracks, candidates, trail and truth drawn').catch((e) => {
    throw new Error(`${e.message}; most drawn: ${JSON.stringify(most)}`);
  });
  const counts = most;
  assert.ok(counts.particleLabels > 0);
  assert.ok((await drawnPixels(page)) > 1000, 'the map canvas shows something');
  const rows = await page.locator('[data-testid=track-list] [data-label]').count();
  assert.ok(rows > 0, 'the track list has rows');
  await shot(page, 'live');

  // Pause: the mission stops ticking; resume: it ticks again.
  await page.click('[data-action=pause]');
  await until(async () => (await env.server.api('GET', `/missions/${mission.id}`)).state === 'paused', 'paused');
  await until(async () => /paused/.test(await page.textContent('[data-testid=mission-state]')), 'badge paused');
  const t0 = await page.evaluate(() => window.__unisatView.t);
  await new Promise((r) => setTimeout(r, 500));
  assert.equal(await page.evaluate(() => window.__unisatView.t), t0, 'no ticks while paused');
  await page.click('[data-action=resume]');
  await until(async () => (await page.evaluate(() => window.__unisatView.t)) > t0 + 2, 'ticks after resume');
  await page.click('[data-action=stop]');
  const confirm = page.locator('[data-testid=confirm-ok]');
  if (await confirm.count()) await confirm.click();
  await until(async () => (await env.server.api('GET', `/missions/${mission.id}`)).state === 'stopped', 'stopped');
  assert.deepEqual(errors, []);
});

test('a built-in scenario starts with one click', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new?scenario=bimodal`);
  await page.waitForSelector('.new-mission[data-scenario=bimodal]');
  // The editor's test hook comes once the map has its size (map.ready), which can be after the
  // scenario is loaded: seen once in a clean-clone run.
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  assert.ok((await page.evaluate(() => window.__unisatEditor.clusters().length)) > 0, 'its clusters are on the map');
  await page.click('[data-testid=scenario-start]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const list = (await env.server.api('GET', '/missions')).missions;
  const m = list.find((x) => x.scenario === 'bimodal');
  assert.ok(m, 'a bimodal mission exists');
  await until(async () => (await env.server.api('GET', `/missions/${m.id}`)).ticks > 0, 'it runs');
  await env.server.api('POST', `/missions/${m.id}/stop`);
  assert.deepEqual(errors, []);
});
