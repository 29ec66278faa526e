// A server with tokens: the app asks for the token once and keeps it for the session.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser({ tokens: [{ name: 'ops', token: 'op-0123456789abcdef', role: 'admin' }] });

test('the token is asked once, a wrong one again, and kept across reloads', async () => {
  await env.server.api('POST', '/missions', { scenario: 'base', name: 'behind a token' });
  const { page } = await openPage(env.browser, `${env.server.url}/#/missions`);
  const input = page.locator('[data-testid=token-input]');
  await input.waitFor();
  await input.fill('wrong-token');
  await page.click('[data-testid=token-ok]');
  await input.waitFor();  // asked again: the server refused it
  await input.fill('op-0123456789abcdef');
  await page.click('[data-testid=token-ok]');
  await until(async () => (await page.locator('[data-testid=mission-row]').count()) === 1, 'the list behind the token');

  await page.reload();
  await until(async () => (await page.locator('[data-testid=mission-row]').count()) === 1, 'the list after a reload');
  assert.equal(await input.count(), 0, 'not asked again');
});
