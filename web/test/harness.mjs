// What the browser tests share: a real `unisat serve` on a loopback port (its own database
// file in a fresh folder), Debian's Chromium driven headless by playwright-core, the REST
// API from Node, and screenshots into the build folder.
// Environment (set by tests/CMakeLists.txt): UNISAT_BINARY, UNISAT_WEB_ROOT, UNISAT_SHOTS.
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before } from 'node:test';
import { chromium } from 'playwright-core';

const env = (name) => {
  const v = process.env[name];
  if (!v) throw new Error(`${name} is not set (run the browser tests through ctest)`);
  return v;
};

// Sends SIGTERM to a child process that is still running and waits until it has exited.
export async function stopProcess(proc) {
  if (proc.exitCode !== null) return;
  const done = new Promise((r) => proc.on('exit', r));
  proc.kill('SIGTERM');
  await done;
}

// Starts a server; resolves when it printed its URL. opts.tokens: [{name, token, role}];
// opts.db: a database file of the caller's, kept when the server stops (so that another server
// can be started on it), instead of a fresh one in a folder of its own.
export async function startServer(opts = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'unisat-web-'));
  const args = ['serve', '--port', '0', '--db', opts.db ?? join(dir, 'unisat.db'), '--web-root', env('UNISAT_WEB_ROOT'),
    '--log-level', 'warn', ...(opts.args ?? [])];
  if (opts.tokens) {
    writeFileSync(join(dir, 'tokens.json'), JSON.stringify({ tokens: opts.tokens }));
    args.push('--tokens', join(dir, 'tokens.json'));
  }
  const proc = spawn(env('UNISAT_BINARY'), args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  const url = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}${log}`)), 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/(http:\/\/127\.0\.0\.1:\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    proc.on('exit', (code) => reject(new Error(`server exited with ${code}: ${out}${log}`)));
  });
  const headers = opts.tokens ? { Authorization: `Bearer ${opts.tokens.find((t) => t.role === 'admin')?.token ?? opts.tokens[0].token}` } : {};
  const api = async (method, path, body) => {
    const res = await fetch(url + '/api/v1' + path, {
      method,
      headers: { ...headers, ...(body !== undefined ? { 'Content-Type': 'application/json' } : {}) },
      body: body !== undefined ? JSON.stringify(body) : undefined,
    });
    const text = await res.text();
    let data = text;
    try { data = JSON.parse(text); } catch { /* not JSON */ }
    if (!res.ok) throw new Error(`${method} ${path}: ${res.status} ${text}`);
    return data;
  };
  return {
    url,
    api,
    log: () => log,
    async stop() {
      await stopProcess(proc);
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

export async function launchBrowser() {
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist',
      '--disable-background-networking', '--disable-component-update', '--no-first-run', '--disable-sync'],
  });
}

// A page at 1280x800 that fails the test on any uncaught page error or console error.
// `contextOptions` go to the browser context as well (e.g. `{ hasTouch: true }`).
// In every page the tests open: window.__testPixels, the pixel read-back that the canvas and
// screenshot checks share (a page function cannot close over Node's code).
//   rgba(source) -> {d, w, h}: a canvas's or an image bitmap's RGBA, through a 2D copy
//   centroid({d, w, h}, test) -> {n, x, y}: the mean pixel (in source pixels, centres) of the
//     pixels for which the expression `test` over d and i (the pixel's first byte) holds
//   toClient({x, y}, rect, {w, h}): source pixels to client pixels over the element's rect
function pagePixels() {
  window.__testPixels = {
    rgba(source) {
      const c = document.createElement('canvas');
      c.width = source.width;
      c.height = source.height;
      const g = c.getContext('2d');
      g.drawImage(source, 0, 0);
      return { d: g.getImageData(0, 0, c.width, c.height).data, w: c.width, h: c.height };
    },
    centroid({ d, w }, test) {
      const hit = new Function('d', 'i', `return ${test};`);
      let n = 0, sx = 0, sy = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (hit(d, i)) {
          const p = i / 4;
          sx += p % w;
          sy += Math.floor(p / w);
          n += 1;
        }
      }
      return { n, x: sx / n + 0.5, y: sy / n + 0.5 };
    },
    toClient({ x, y }, rect, { w, h }) {
      return { x: rect.left + x * (rect.width / w), y: rect.top + y * (rect.height / h) };
    },
  };
}

export async function openPage(browser, url, viewport = { width: 1280, height: 800 }, contextOptions = {}) {
  const context = await browser.newContext({ viewport, ...contextOptions });
  await context.addInitScript(pagePixels);
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of 4\d\d/.test(m.text())) errors.push(`console error: ${m.text()}`);
  });
  await page.goto(url);
  return { page, context, errors };
}

export async function shot(page, name) {
  const dir = env('UNISAT_SHOTS');
  mkdirSync(dir, { recursive: true });
  await page.screenshot({ path: join(dir, `${name}.png`) });
}

// Polls fn() (sync or async) until it returns a truthy value; throws with `what` on timeout.
export async function until(fn, what, timeoutMs = 20000) {
  const end = Date.now() + timeoutMs;
  let last;
  while (Date.now() < end) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`timed out waiting for ${what} (last: ${last instanceof Error ? last.message : JSON.stringify(last)})`);
}

// Counts the pixels of the map's WebGL canvas that differ from its most common colour
// (the background): > 0 means something was drawn. Reads the canvas back through a 2D copy.
export async function drawnPixels(page, selector = '[data-testid=map] canvas') {
  return page.$eval(selector, (canvas) => {
    const { d } = window.__testPixels.rgba(canvas);
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4 * 7) {
      const k = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
    let bg = 0, top = -1;
    for (const [k, n] of counts) if (n > top) { top = n; bg = k; }
    let other = 0;
    for (const [k, n] of counts) if (k !== bg) other += n;
    return other;
  });
}

// The centroid (client pixels) of the pixels of a canvas (default: the map's WebGL canvas)
// for which `test` holds (an expression over d and i, see pagePixels), their count and the
// canvas's pixel count.
export async function canvasCentroid(page, test, selector = '[data-testid=map] canvas') {
  return page.$eval(selector, (canvas, t) => {
    const px = window.__testPixels;
    const img = px.rgba(canvas);
    const c = px.centroid(img, t);
    return { n: c.n, ...px.toClient(c, canvas.getBoundingClientRect(), img), drawn: img.w * img.h };
  }, test);
}

// The same over a screenshot of an element (an SVG, or whatever is drawn over it).
export async function screenshotCentroid(page, selector, test) {
  const png = await page.locator(selector).screenshot();
  const box = await page.locator(selector).boundingBox();
  return page.evaluate(async ([b64, t, b]) => {
    const px = window.__testPixels;
    const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
    const img = px.rgba(await createImageBitmap(blob));
    const c = px.centroid(img, t);
    return { n: c.n, ...px.toClient(c, { left: b.x, top: b.y, width: b.width, height: b.height }, img) };
  }, [png.toString('base64'), test, box]);
}

// The mean RGB of a canvas's pixels within `r` px of a client point (default: the map's canvas).
export async function colourAt(page, [x, y], r = 2, selector = '[data-testid=map] canvas') {
  return page.$eval(selector, (canvas, [cx, cy, rr]) => {
    const { d, w, h } = window.__testPixels.rgba(canvas);
    const rect = canvas.getBoundingClientRect();
    const px = Math.round((cx - rect.left) * (canvas.width / rect.width));
    const py = Math.round((cy - rect.top) * (canvas.height / rect.height));
    const sum = [0, 0, 0];
    let n = 0;
    for (let yy = py - rr; yy <= py + rr; ++yy) {
      for (let xx = px - rr; xx <= px + rr; ++xx) {
        if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
        const i = 4 * (yy * w + xx);
        for (let k = 0; k < 3; ++k) sum[k] += d[i + k];
        n += 1;
      }
    }
    return sum.map((v) => Math.round(v / n));
  }, [x, y, r]);
}

// A short simulated mission of one's own from a built-in scenario's definition (a built-in
// mission cannot change its duration): created (draft) through the API.
export async function createShort(server, { scenario = 'base', duration = 80, speed = 0, seed = 1, name } = {}) {
  const { scenarios } = await server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === scenario).definition);
  Object.assign(def, { duration, speed, seed, name: name ?? `${scenario} x${duration}`, source: 'simulated' });
  return server.api('POST', '/missions', def);
}

// One server and one browser for a test file: started before its tests (then `setup(server)`
// runs), stopped after them. Returns {server, browser}, filled in once started.
export function withServerAndBrowser(opts = {}, setup = undefined) {
  const env = { server: null, browser: null };
  before(async () => {
    env.server = await startServer(opts);
    env.browser = await launchBrowser();
    await setup?.(env.server);
  });
  after(async () => {
    await env.browser?.close();
    await env.server?.stop();
  });
  return env;
}

