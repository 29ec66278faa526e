// The missions list in a real browser: states, open, re-run, export and delete (confirmed), and
// the database's integrity check shown above it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createShort, openPage, shot, startServer, until, withServerAndBrowser } from './harness.mjs';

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

test('a database that fails its integrity check is shown above the list, which is still served', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'unisat-web-corrupt-'));
  try {
    const file = join(dir, 'unisat.db');
    const first = await startServer({ db: file });
    const m = await createShort(first, { duration: 200, seed: 3, name: 'stored before the damage' });
    await first.api('POST', `/missions/${m.id}/start`);
    await until(async () => (await first.api('GET', `/missions/${m.id}`)).state === 'finished', 'finished', 120000);
    await first.stop();
    // Two pages of the history overwritten, past the schema: the server starts and checks it.
    const bytes = readFileSync(file);
    const at = Math.floor(bytes.length / 4096 * 3 / 4) * 4096;
    for (let i = at; i < at + 2 * 4096; ++i) bytes[i] = (i * 31 + 7) & 0xff;
    writeFileSync(file, bytes);
    const server = await startServer({ db: file, args: ['--db-check', 'full'] });
    try {
      const { page, errors } = await openPage(env.browser, `${server.url}/#/missions`);
      await until(async () => (await page.locator('[data-testid=mission-row]').count()) === 1, 'the stored mission listed');
      await page.reload();  // the check of a small file ends within the first load or soon after
      await until(async () => (await page.getAttribute('[data-testid=db-health]', 'data-state')) === 'corrupt', 'the warning', 30000);
      assert.ok(await page.isVisible('[data-testid=db-health]'));
      const text = await page.textContent('[data-testid=db-health]');
      assert.match(text, /^The database failed its integrity check \(full check, \d+ problems?; first: .+\)\. The server serves what it can read/);
      assert.equal(await page.locator('[data-testid=mission-row]').count(), 1);
      assert.deepEqual(errors, []);
    } finally {
      await server.stop();
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
