// The search area in a real browser: the operator clicks its polygon on the New mission map
// (a vertex west of the axis is moved onto it, the workspace grows to contain it), the
// server's field errors under /workspace/boundary and /agent/start appear beside their
// fields, the mission is created with the boundary, and the live and replay maps draw it
// (and the agent stays inside it). A stored definition loaded into the editor shows it again;
// its vertices drag (a move that makes it self-intersect is refused); Delete and "Clear search
// area" remove it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, shot, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser();

// The clicks (world metres) and the polygon they make: the fifth is west of the axis.
const CLICKS = [[100, 100], [900, 150], [1400, 900], [500, 1100], [-40, 300]];
const EXPECTED = [[100, 100], [900, 150], [1400, 900], [500, 1100], [0, 300]];

async function clickAt(page, p) {
  const [x, y] = await page.evaluate((q) => window.__unisatEditor.toScreen(q), p);
  const box = await page.locator('[data-testid=editor-map]').boundingBox();
  assert.ok(x > box.x && x < box.x + box.width && y > box.y && y < box.y + box.height, `(${p}) is on the map at ${x}, ${y}`);
  await page.mouse.click(x, y);
}

const close = (a, b, tol = 3) => a.length === b.length && a.every((p, i) => Math.abs(p[0] - b[i][0]) <= tol && Math.abs(p[1] - b[i][1]) <= tol);

function inside([x, y], poly) {
  let odd = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i];
    const [xj, yj] = poly[j];
    if ((yi > y) !== (yj > y) && x < xi + ((y - yi) * (xj - xi)) / (yj - yi)) odd = !odd;
  }
  return odd;
}

// Whether the field error of `ptr` is shown beside the element carrying data-pointer=`field`.
async function besideField(page, ptr, field) {
  return page.evaluate(([p, f]) => {
    const a = document.querySelector(`[data-pointer="${f}"]:not(.field-error)`).getBoundingClientRect();
    const m = document.querySelector(`.field-error[data-pointer="${p}"]`).getBoundingClientRect();
    return Math.abs(m.top - a.top) < 80 && Math.abs(m.left - a.left) < 400;
  }, [ptr, field]);
}

let created = null; // {id, boundary}

test('a search area drawn on the map is checked by the server, stored and drawn live and in replay', async () => {
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForSelector('[data-testid=editor-map]');
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, 'no search area to begin with');
  assert.equal(await page.textContent('[data-testid=search-area-summary]'), 'none (the whole rectangle)');

  // The tool: its button explains it; the A key selects it too.
  const button = page.locator('button[data-tool=area]');
  assert.match(await button.getAttribute('title'), /Search area \(A\).*vertices/);
  await page.locator('[data-testid=editor-map]').focus();
  await page.keyboard.press('a');
  assert.equal(await button.getAttribute('aria-pressed'), 'true', 'A selects the search-area tool');

  // Five clicks, then a click on the first vertex closes the polygon.
  for (const p of CLICKS) await clickAt(page, p);
  assert.match(await page.textContent('.map-toast'), /x, y \u2265 0/, 'the vertex west of the axis was moved onto it, and the operator told');
  assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, 'not set before it is closed');
  await clickAt(page, CLICKS[0]);
  const boundary = await page.evaluate(() => window.__unisatEditor.boundary());
  assert.ok(close(boundary, EXPECTED), `the drawn boundary ${JSON.stringify(boundary)}`);
  assert.equal(boundary[4][0], 0, 'clipped onto the axis exactly');
  assert.ok(boundary.flat().every((v) => Number.isInteger(v)), 'snapped to whole metres at this zoom');
  const ws = await page.evaluate(() => window.__unisatEditor.workspace());
  assert.equal(ws.width, boundary[2][0], 'the workspace grew east to contain the search area');
  assert.equal(ws.height, 1230, 'and kept its height');
  assert.match(await page.textContent('.map-toast'), /grew/);
  const outline = page.locator('[data-testid=search-area]');
  assert.equal(await outline.count(), 1, 'the outline is drawn');
  assert.equal(await outline.getAttribute('data-vertices'), '5');
  assert.ok((await outline.boundingBox()).width > 300, 'the outline has its size on the map');
  assert.match(await page.textContent('[data-testid=workspace] .ws-label'), /search area 5 vertices, \d/);
  assert.match(await page.textContent('[data-testid=search-area-summary]'), /^5 vertices, [\d.]+ (ha|km\u00b2)$/);
  assert.deepEqual((await page.evaluate(() => window.__unisatEditor.definition())).workspace.boundary, boundary, 'sent in the body');
  await shot(page, 'new-mission-search-area');

  // A cluster in it (a mission needs one), drawn with the Gaussian tool.
  await page.click('button[data-tool=gaussian]');
  const [gx, gy] = await page.evaluate(() => window.__unisatEditor.toScreen([600, 700]));
  const [hx, hy] = await page.evaluate(() => window.__unisatEditor.toScreen([700, 700]));
  await page.mouse.move(gx, gy);
  await page.mouse.down();
  await page.mouse.move(hx, hy, { steps: 8 });
  await page.mouse.up();
  assert.equal((await page.evaluate(() => window.__unisatEditor.clusters())).length, 1);

  // The workspace narrowed by hand below the search area: the server names the vertex and the
  // page shows it beside the search-area field.
  await page.fill('[data-pointer="/name"]', 'browser test: search area');
  await page.fill('[data-pointer="/duration"]', '60');
  await page.fill('[data-pointer="/speed"]', '20');
  await page.fill('[data-pointer="/workspace/width"]', '1000');
  await page.click('[data-testid=create-draft]');
  const wsErr = page.locator('.field-error[data-pointer^="/workspace/boundary"]');
  await wsErr.waitFor();
  assert.equal(await wsErr.getAttribute('data-pointer'), '/workspace/boundary/2', 'the vertex at x = 1400');
  assert.match(await wsErr.textContent(), /inside/);
  assert.ok(await besideField(page, '/workspace/boundary/2', '/workspace/boundary'), 'beside the search-area field');
  assert.equal(await page.locator('[data-testid=search-area-field] + .field-error').count(), 1, 'right after it');
  await shot(page, 'new-mission-search-area-error');
  await page.fill('[data-pointer="/workspace/width"]', String(ws.width));
  assert.equal(await wsErr.count(), 0, 'the error goes once the width changes');

  // An agent start inside the rectangle but outside the search area.
  await page.fill('[data-pointer="/agent/start/0"]', '1300');
  await page.fill('[data-pointer="/agent/start/1"]', '100');
  await page.click('[data-testid=create-draft]');
  const agentErr = page.locator('.field-error[data-pointer="/agent/start"]');
  await agentErr.waitFor();
  assert.match(await agentErr.textContent(), /inside the workspace/);
  assert.ok(await besideField(page, '/agent/start', '/agent/start/0'), 'beside the agent start');
  assert.equal((await env.server.api('GET', '/missions')).missions.length, 0, 'nothing was created');

  // Back inside: created and started.
  await page.fill('[data-pointer="/agent/start/0"]', '600');
  await page.fill('[data-pointer="/agent/start/1"]', '600');
  await page.click('[data-testid=create-start]');
  await page.waitForFunction(() => document.body.dataset.screen === 'live');
  const [mission] = (await env.server.api('GET', '/missions')).missions;
  const def = await env.server.api('GET', `/missions/${mission.id}/definition`);
  assert.deepEqual(def.workspace.boundary, boundary, 'the stored definition has the boundary');
  assert.equal(def.workspace.width, ws.width);
  created = { id: mission.id, boundary };

  // Live: the base layer draws the search area's five edges; Fit shows it whole.
  await page.waitForFunction(() => window.__unisatView?.base().searchArea > 0);
  const base = await page.evaluate(() => window.__unisatView.base());
  assert.equal(base.searchArea, 5, `the search area's edges drawn: ${JSON.stringify(base)}`);
  assert.equal(base.workspace, 4, 'the rectangle is still drawn (faint)');
  assert.deepEqual(await page.evaluate(() => window.__unisatView.workspace().boundary), boundary);
  await page.mouse.move(640, 400);
  await page.mouse.wheel(0, 600); // zoom out, then Fit again
  await page.click('[data-testid=map] [data-action=fit]');
  const fitted = await page.evaluate((b) => b.map((p) => window.__unisatView.toScreen(p)), boundary);
  const mapBox = await page.locator('[data-testid=map]').boundingBox();
  for (const [x, y] of fitted) assert.ok(x >= mapBox.x && x <= mapBox.x + mapBox.width && y >= mapBox.y && y <= mapBox.y + mapBox.height, `vertex on screen at ${x}, ${y}`);
  const span = (vs) => Math.max(...vs) - Math.min(...vs);
  const fill = Math.max(span(fitted.map((p) => p[0])) / mapBox.width, span(fitted.map((p) => p[1])) / mapBox.height);
  assert.ok(fill > 0.5, `Fit fills the map with the search area (${fill.toFixed(2)} of it)`);

  // The agent flies inside the search area.
  const seen = [];
  await until(async () => {
    const a = await page.evaluate(() => window.__unisatView.lastTick?.agent ?? null);
    if (a) seen.push([a.x, a.y]);
    return seen.length >= 10 && (await page.evaluate(() => window.__unisatView.t)) > 20;
  }, 'ticks with the agent');
  for (const p of seen) assert.ok(inside(p, boundary), `agent at ${p} inside the search area`);
  await shot(page, 'live-search-area');
  const ended = async () => ['finished', 'stopped'].includes((await env.server.api('GET', `/missions/${mission.id}`)).state);
  if (!(await ended())) await env.server.api('POST', `/missions/${mission.id}/stop`).catch(() => {}); // it may just have finished
  await until(ended, 'the mission ended');

  // Replay draws it too.
  await page.goto(`${env.server.url}/#/missions/${mission.id}/replay`);
  await page.waitForFunction(() => window.__unisatView?.mode === 'replay' && window.__unisatView.base().searchArea > 0);
  assert.equal(await page.evaluate(() => window.__unisatView.base().searchArea), 5);
  await page.waitForSelector('[data-testid=map] canvas');
  await shot(page, 'replay-search-area');
  assert.deepEqual(errors, []);
});

test('a stored definition with a search area loads into the editor; a vertex drags; Delete and Clear remove it', async () => {
  assert.ok(created, 'the first test created a mission');
  const def = await env.server.api('GET', `/missions/${created.id}/definition`);
  const { page, errors } = await openPage(env.browser, `${env.server.url}/#/new`);
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  await page.evaluate((d) => window.__unisatEditor.load(d), def);
  assert.deepEqual(await page.evaluate(() => window.__unisatEditor.boundary()), created.boundary, 'loaded');
  assert.equal(await page.locator('[data-testid=search-area]').getAttribute('data-vertices'), '5', 'and drawn');

  // Select it by its outline (the middle of its first edge), then Delete.
  const [a, b] = created.boundary;
  await page.click('button[data-tool=select]');
  await clickAt(page, [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]);
  assert.ok(await page.evaluate(() => document.querySelector('.search-area.selected') !== null), 'selected');
  assert.equal(await page.locator('.area-handles .handle').count(), 5, 'with a handle per vertex');

  // Its vertex 1 dragged; then dragged where the polygon would cross itself: put back.
  const dragVertex = async (from, to) => {
    const [ax, ay] = await page.evaluate((p) => window.__unisatEditor.toScreen(p), from);
    const [bx, by] = await page.evaluate((p) => window.__unisatEditor.toScreen(p), to);
    await page.mouse.move(ax, ay);
    await page.mouse.down();
    await page.mouse.move(bx, by, { steps: 8 });
    await page.mouse.up();
  };
  await dragVertex(b, [950, 200]);
  const moved = await page.evaluate(() => window.__unisatEditor.boundary());
  assert.ok(close([moved[1]], [[950, 200]]), `vertex 1 moved to ${moved[1]}`);
  await dragVertex(moved[1], [300, 1200]);
  assert.deepEqual(await page.evaluate(() => window.__unisatEditor.boundary()), moved, 'a self-intersecting move is put back');
  assert.match(await page.textContent('.map-toast'), /refused: the polygon intersects itself/);
  await page.keyboard.press('Delete');
  assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, 'Delete removed it');
  assert.equal(await page.locator('[data-testid=search-area]').count(), 0);
  assert.equal((await page.evaluate(() => window.__unisatEditor.definition())).workspace.boundary, undefined, 'not sent');

  // Again, and the panel's button.
  await page.evaluate((d) => window.__unisatEditor.load(d), def);
  assert.equal(await page.locator('[data-testid=search-area]').count(), 1);
  await page.click('[data-action=clear-area]');
  assert.equal(await page.evaluate(() => window.__unisatEditor.boundary()), null, 'Clear removed it');
  assert.equal(await page.locator('[data-testid=search-area]').count(), 0);
  assert.equal(await page.textContent('[data-testid=search-area-summary]'), 'none (the whole rectangle)');
  assert.ok(await page.locator('[data-action=clear-area]').isDisabled(), 'nothing left to clear');

  // Typed in the panel (metres, without an origin): the polygon and a self-intersecting one refused.
  const text = page.locator('[data-testid=search-area-vertices]');
  await text.fill('100 100; 900 100; 900 700; 100 700');
  await text.dispatchEvent('change');
  assert.deepEqual(await page.evaluate(() => window.__unisatEditor.boundary()), [[100, 100], [900, 100], [900, 700], [100, 700]]);
  assert.equal(await page.locator('[data-testid=search-area]').getAttribute('data-vertices'), '4', 'drawn');
  await text.fill('100 100; 900 700; 900 100; 100 700');
  await text.dispatchEvent('change');
  assert.match(await page.textContent('.area-error'), /^Search-area vertices: the polygon intersects itself\.$/);
  assert.deepEqual(await page.evaluate(() => window.__unisatEditor.boundary()), [[100, 100], [900, 100], [900, 700], [100, 700]], 'unchanged');
  assert.deepEqual(errors, []);
});
