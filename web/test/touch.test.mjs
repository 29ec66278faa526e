// Touch, at tablet size, in Chromium with touch emulation (Chrome DevTools Protocol touch
// events, which the page receives as touch pointer events): on the New mission map a tap
// places a polygon's vertices and a Gaussian cluster, a finger drags a vertex handle, one
// finger pans and two fingers pinch to zoom; the live map pans and pinches too. And the
// legend: open on a tablet, collapsed on a phone (390 x 844), where it would cover the map.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createShort, openPage, until, withServerAndBrowser } from './harness.mjs';

const env = withServerAndBrowser();
const TABLET = { width: 768, height: 1024 };

async function touchPage(url, viewport = TABLET) {
  const { page, context, errors } = await openPage(env.browser, url, viewport, { hasTouch: true, isMobile: false });
  const cdp = await context.newCDPSession(page);
  const touch = (type, points) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
  return {
    page,
    errors,
    context,
    async tap([x, y]) {
      await touch('touchStart', [[x, y]]);
      await touch('touchEnd', []);
      await page.waitForTimeout(60);
    },
    // fingers: [[from, to], ...] moved together in `steps`
    async gesture(fingers, steps = 8) {
      await touch('touchStart', fingers.map((f) => f[0]));
      for (let i = 1; i <= steps; ++i) {
        const t = i / steps;
        await touch('touchMove', fingers.map(([a, b]) => [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]));
      }
      await touch('touchEnd', []);
      await page.waitForTimeout(60);
    },
  };
}

const screenOf = (page, p) => page.evaluate((q) => window.__unisatEditor.toScreen(q), p);
const worldOf = (page, p) => page.evaluate((q) => window.__unisatEditor.toWorld(q), p);
const near = (a, b, tol) => Math.hypot(a[0] - b[0], a[1] - b[1]) <= tol;

test('the editor by touch: tap vertices and clusters, drag a handle, pan and pinch', async () => {
  const t = await touchPage(`${env.server.url}/#/new`);
  const { page } = t;
  await page.waitForFunction(() => window.__unisatEditor !== undefined);
  await page.waitForTimeout(300);
  const box = await page.locator('[data-testid=editor-map]').boundingBox();
  const mid = [box.x + box.width / 2, box.y + box.height / 2];

  // A polygon: tap the tool, three vertices, then the first vertex again to close it.
  await t.tap(await page.locator('button[data-tool=polygon]').boundingBox().then((b) => [b.x + b.width / 2, b.y + b.height / 2]));
  const world = [[300, 300], [700, 320], [500, 650]];
  for (const w of world) await t.tap(await screenOf(page, w));
  await t.tap(await screenOf(page, world[0]));
  let clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.equal(clusters.length, 1);
  assert.equal(clusters[0].spatial.type, 'uniform_polygon');
  assert.ok(clusters[0].spatial.vertices.every((v, i) => near(v, world[i], 6)), JSON.stringify(clusters[0].spatial.vertices));

  // Drag its second vertex's handle with a finger (the select tool, the polygon selected).
  await t.tap(await page.locator('button[data-tool=select]').boundingBox().then((b) => [b.x + b.width / 2, b.y + b.height / 2]));
  await page.evaluate(() => window.__unisatEditor.select(0));
  const from = await screenOf(page, world[1]);
  const to = await screenOf(page, [800, 420]);
  await t.gesture([[from, to]]);
  clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.ok(near(clusters[0].spatial.vertices[1], [800, 420], 8), `vertex dragged to ${clusters[0].spatial.vertices[1]}`);

  // A Gaussian cluster: tap the tool, tap its mean.
  await t.tap(await page.locator('button[data-tool=gaussian]').boundingBox().then((b) => [b.x + b.width / 2, b.y + b.height / 2]));
  await t.tap(await screenOf(page, [900, 900]));
  clusters = await page.evaluate(() => window.__unisatEditor.clusters());
  assert.equal(clusters.length, 2);
  assert.ok(near(clusters[1].spatial.mean, [900, 900], 6), `mean ${clusters[1].spatial.mean}`);

  // One finger on empty ground pans (select tool): the world point under it follows it.
  await t.tap(await page.locator('button[data-tool=select]').boundingBox().then((b) => [b.x + b.width / 2, b.y + b.height / 2]));
  const ground = [box.x + 40, box.y + box.height - 40];
  const under = await worldOf(page, ground);
  const moved = [ground[0] + 100, ground[1] - 60];
  await t.gesture([[ground, moved]]);
  assert.ok(near(await screenOf(page, under), moved, 3), 'the ground followed the finger');

  // Two fingers spread apart zoom in about their midpoint.
  const a = await screenOf(page, [0, 0]);
  const b = await screenOf(page, [1000, 0]);
  const before = Math.hypot(b[0] - a[0], b[1] - a[1]);
  const centre = await worldOf(page, mid);
  await t.gesture([[[mid[0] - 60, mid[1]], [mid[0] - 150, mid[1]]], [[mid[0] + 60, mid[1]], [mid[0] + 150, mid[1]]]]);
  const a2 = await screenOf(page, [0, 0]);
  const b2 = await screenOf(page, [1000, 0]);
  const ratio = Math.hypot(b2[0] - a2[0], b2[1] - a2[1]) / before;
  assert.ok(Math.abs(ratio - 2.5) < 0.1, `pinched 120 -> 300 px: zoomed by ${ratio.toFixed(3)}`);
  assert.ok(near(await screenOf(page, centre), mid, 3), 'the midpoint stays put');
  assert.equal((await page.evaluate(() => window.__unisatEditor.clusters())).length, 2, 'the gestures changed no cluster');

  // A pinch with the Gaussian tool creates no cluster: the first finger's one is taken back.
  await t.tap(await page.locator('button[data-tool=gaussian]').boundingBox().then((b) => [b.x + b.width / 2, b.y + b.height / 2]));
  await t.gesture([[[mid[0] - 80, mid[1] + 20], [mid[0] - 40, mid[1] + 20]], [[mid[0] + 80, mid[1] + 20], [mid[0] + 40, mid[1] + 20]]]);
  assert.equal((await page.evaluate(() => window.__unisatEditor.clusters())).length, 2, 'no cluster from a pinch');
  assert.deepEqual(t.errors, []);
  await t.context.close();
});

test('the live map pans and pinches by touch', async () => {
  const m = await createShort(env.server, { duration: 10, seed: 3 });
  const t = await touchPage(`${env.server.url}/#/missions/${m.id}`);
  const { page } = t;
  await page.waitForFunction(() => window.__unisatView?.mission?.state === 'draft');
  await page.waitForTimeout(500);
  const box = await page.locator('[data-testid=map]').boundingBox();
  const mid = [box.x + box.width / 2, box.y + box.height / 2];
  const at = (p) => page.evaluate((q) => window.__unisatView.toScreen(q), p);
  const a = await at([0, 0]);
  const b = await at([1000, 0]);
  await t.gesture([[[mid[0] - 50, mid[1]], [mid[0] - 100, mid[1]]], [[mid[0] + 50, mid[1]], [mid[0] + 100, mid[1]]]], 10);
  await page.waitForTimeout(400);
  const a2 = await at([0, 0]);
  const b2 = await at([1000, 0]);
  const ratio = Math.hypot(b2[0] - a2[0], b2[1] - a2[1]) / Math.hypot(b[0] - a[0], b[1] - a[1]);
  assert.ok(ratio > 1.5, `pinch zoomed the live map by ${ratio.toFixed(2)}`);
  const o = await at([500, 500]);
  await t.gesture([[mid, [mid[0] + 80, mid[1] + 60]]], 10);
  await page.waitForTimeout(400);
  const o2 = await at([500, 500]);
  assert.ok(Math.hypot(o2[0] - o[0] - 80, o2[1] - o[1] - 60) < 25, `a finger panned the map by ${o2[0] - o[0]}, ${o2[1] - o[1]}`);
  assert.deepEqual(t.errors, []);
  await t.context.close();
});

test('the legend is open on a tablet and collapsed on a phone', async () => {
  const m = await createShort(env.server, { duration: 10, seed: 4 });
  for (const [viewport, open] of [[TABLET, true], [{ width: 1024, height: 768 }, true], [{ width: 390, height: 844 }, false]]) {
    const t = await touchPage(`${env.server.url}/#/missions/${m.id}`, viewport);
    await t.page.waitForSelector('[data-testid=legend]');
    assert.equal(await t.page.$eval('[data-testid=legend]', (d) => d.open), open, `${viewport.width} x ${viewport.height}`);
    if (!open) {
      // a tap on its summary opens it
      const s = await t.page.locator('[data-testid=legend] summary').boundingBox();
      await t.tap([s.x + s.width / 2, s.y + s.height / 2]);
      await until(() => t.page.$eval('[data-testid=legend]', (d) => d.open), 'the legend opened');
    }
    assert.deepEqual(t.errors, []);
    await t.context.close();
  }
});
