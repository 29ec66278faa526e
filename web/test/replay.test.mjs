// The analyst's path in a real browser: open a finished mission's replay from the database,
// pause, seek by tick, by the scrubber and by the keyboard, and see exactly the stored tick's
// state; hover a track to see its history.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createShort, drawnPixels, openPage, shot, until, withServerAndBrowser } from './harness.mjs';

let id;
const env = withServerAndBrowser({}, async (server) => {
  const m = await createShort(server, { duration: 160, seed: 5, name: 'replay test' });
  id = m.id;
  await server.api('POST', `/missions/${id}/start`);
  await until(async () => (await server.api('GET', `/missions/${id}`)).state === 'finished', 'the mission finished', 120000);
});

const view = (page) => page.evaluate(() => {
  const v = window.__unisatView;
  return v ? { t: v.t, replay: v.replay, counts: v.counts() } : null;
});

async function storedTick(t) {
  const r = await env.server.api('GET', `/missions/${id}/ticks?from=${t}&to=${t}`);
  return r.ticks.find((x) => x.t === t);
}

async function shownLabels(page) {
  return page.$$eval('[data-testid=track-list] [data-label]', (rows) => rows.map((r) => r.dataset.label).sort());
}

test('the replay shows each stored tick as it was and seeks by tick, time and key', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions/${id}/replay`);
  await until(async () => (await view(page))?.replay?.state, 'the replay status');
  await page.click('[data-action=play]');  // pause
  await until(async () => (await view(page)).replay.state === 'paused', 'paused');

  // Jump to tick 120.
  await page.fill('[data-testid=jump-tick]', '120');
  await page.press('[data-testid=jump-tick]', 'Enter');
  await until(async () => (await view(page)).t === 120, 'tick 120 shown');
  const stored = await storedTick(120);
  assert.ok(stored, 'tick 120 is stored');
  await until(async () => JSON.stringify(await shownLabels(page)) === JSON.stringify(stored.estimates.map((e) => e.label).sort()),
    'the track list is tick 120\'s estimates');
  assert.match(await page.textContent('[data-testid=tick]'), /120/);
  const lastTick = await page.evaluate(() => window.__unisatView.lastTick);
  assert.deepEqual(lastTick.agent, stored.agent, 'the agent where it was at tick 120');
  assert.deepEqual(lastTick.cardinality, stored.cardinality);
  // The search readout of tick 120: a row per area with its POA now and at the start, and
  // P(all found) in the summary line.
  const poaText = (a) => `${(100 * a.poa).toFixed(1)}% (${(100 * a.poa_start).toFixed(1)}%)`;
  await until(async () => {
    const rows = await page.$$eval('[data-testid=area-table] [data-area]', (rs) => rs.map((r) => [r.dataset.area, r.children[1].textContent]));
    return rows.length === stored.areas.length && stored.areas.every((a) => rows.find((r) => r[0] === String(a.cluster))?.[1] === poaText(a));
  }, 'the area table shows tick 120\'s POA');
  assert.ok((await page.textContent('[data-testid=search-summary]')).includes(`P(all found) ${(100 * stored.mission.p_all_found).toFixed(1)}%`));
  // The plan's outlook: its horizon and P(all found) now and predicted.
  const o = stored.plan.outlook;
  assert.ok(o, 'tick 120 has a plan with an outlook');
  const ot = await page.textContent('[data-testid=plan-outlook]');
  assert.ok(ot.includes(`next ${o.horizon} steps`) && ot.includes(`${(100 * o.predicted.mission.p_all_found).toFixed(1)}%`), ot);
  await until(async () => (await view(page)).counts.particles > 0, 'particles of tick 120 drawn');
  assert.ok((await drawnPixels(page)) > 1000, 'the map canvas shows something');

  // The keyboard: Right shows the next tick, Left the previous one.
  await page.locator('[data-testid=map]').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('ArrowRight');
  await until(async () => (await view(page)).t === 121, 'tick 121 after ArrowRight');
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowLeft');
  await until(async () => (await view(page)).t === 119, 'tick 119 after two ArrowLeft');

  // The scrubber is indexed by time: mission time 40 s is tick 40 (dt = 1 s).
  await page.$eval('[data-testid=scrubber]', (s) => {
    s.value = '40';
    s.dispatchEvent(new Event('input', { bubbles: true }));
    s.dispatchEvent(new Event('change', { bubbles: true }));
  });
  await until(async () => (await view(page)).t === 40, 'tick 40 after the scrubber');

  // Hovering a track shows its history.
  const est = (await storedTick(40)).estimates.find((e) => e.r > 0.5) ?? (await storedTick(40)).estimates[0];
  const [x, y] = await page.evaluate((p) => window.__unisatView.toScreen(p), est.mean);
  await page.mouse.move(x, y);
  const tip = page.locator('[data-testid=track-tooltip]');
  await tip.waitFor({ state: 'visible', timeout: 10000 });
  assert.match(await tip.textContent(), /[cb]\d+:\d+/);
  await shot(page, 'replay');

  // Play at 16x in reverse from tick 40: it goes back to the first tick and ends.
  await page.selectOption('[data-testid=replay-speed]', '16');
  await page.click('[data-action=reverse]');
  await page.click('[data-action=play]');
  await until(async () => {
    const v = await view(page);
    return v.replay.direction === 'reverse' && v.replay.speed === 16 && (v.t < 40 || v.replay.state === 'ended');
  }, 'playing in reverse at 16x');
  // Space pauses.
  await page.locator('[data-testid=map]').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Space');
  await until(async () => ['paused', 'ended'].includes((await view(page)).replay.state), 'space paused it');
  assert.deepEqual(errors, []);
});
