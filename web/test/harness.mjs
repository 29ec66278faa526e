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

// Starts a server; resolves when it printed its URL. opts.tokens: [{name, token, role}].
export async function startServer(opts = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'unisat-web-'));
  const args = ['serve', '--port', '0', '--db', join(dir, 'unisat.db'), '--web-root', env('UNISAT_WEB_ROOT'),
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
      if (proc.exitCode === null) {
        const done = new Promise((r) => proc.on('exit', r));
        proc.kill('SIGTERM');
        await done;
      }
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
export async function openPage(browser, url, viewport = { width: 1280, height: 800 }, contextOptions = {}) {
  const context = await browser.newContext({ viewport, ...contextOptions });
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
    const c = document.createElement('canvas');
    c.width = canvas.width;
    c.height = canvas.height;
    const g = c.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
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

