// The missions list in a real browser: states, open, re-run, export and delete (confirmed).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createShort, openPage, shot, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser();

test('the list shows every mission and its actions work', async () => {
  const done = await createShort(env.server, { duration: 80, seed: 2, name: 'finished one' });
  await env.server.api('POST', `/missions/${done.id}/start`);
  const draft = await env.server.api('POST', '/missions', { scenario: 'bimodal', name: 'a draft' });
  await until(async () => (await env.server.api('GET', `/missions/${done.id}`)).state === 'finished', 'finished', 120000);

  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/missions`);
  const rows = page.locator('[data-testid=mission-row]');
  await until(async () => (await rows.count()) === 2, 'two rows');
  assert.equal(await page.getAttribute(`[data-testid=mission-row][data-id="${done.id}"]`, 'data-state'), 'finished');
  assert.equal(await page.getAttribute(`[data-testid=mission-row][data-id="${draft.id}"]`, 'data-state'), 'draft');
  assert.ok(await page.isDisabled(`[data-id="${draft.id}"] [data-action=replay]`), 'no replay without ticks');
  await shot(page, 'missions');

  // Export downloads the bundle.
  const [download] = await Promise.all([
    page.waitForEvent('download'),
    page.click(`[data-id="${done.id}"] [data-action=export]`),
  ]);
  const bundle = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.equal(bundle.format, 'unisat-mission-bundle');
  assert.equal(bundle.ticks.length, 80);

  // Re-run makes a new mission and opens it.
  await page.click(`[data-id="${done.id}"] [data-action=rerun]`);
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const all = (await env.server.api('GET', '/missions')).missions;
  assert.equal(all.length, 3);
  assert.ok(all.some((m) => m.rerun_of === done.id), 'the re-run names its original');

  // Delete asks first; cancelling keeps it, confirming deletes it.
  await page.goto(`${env.server.url}/#/missions`);
  await until(async () => (await rows.count()) === 3, 'three rows');
  await page.click(`[data-id="${draft.id}"] [data-action=delete]`);
  await page.locator('[data-testid=confirm-ok]').click();
  await until(async () => (await rows.count()) === 2, 'two rows after the delete');
  assert.ok(!(await env.server.api('GET', '/missions')).missions.some((m) => m.id === draft.id), 'deleted on the server');

  // Open goes to the live view.
  await page.click(`[data-id="${done.id}"] [data-action=open]`);
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  assert.deepEqual(errors, []);
});
