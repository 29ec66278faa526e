// What the bridge's end-to-end tests share: a real `unisat serve` (the browser tests'
// harness), the real bridge process (server/mavlink/unisat-mavlink.mjs), simulated autopilots
// (server/mavlink/sim/autopilot.mjs), and the mission's detector: `unisat sense`, the engine's ground
// truth and simulated sensor for the same scenario and seed, sensing from where the simulated
// autopilot really is. Environment (tests/CMakeLists.txt): UNISAT_BINARY, UNISAT_WEB_ROOT.
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { enuFrame } from '../../../web/src/geo/enu.js';
import { startServer, stopProcess } from '../../../web/test/harness.mjs';
import { SimAutopilot } from '../sim/autopilot.mjs';

export { startServer, SimAutopilot, enuFrame };

const here = dirname(fileURLToPath(import.meta.url));

export const ORIGIN = { lat: 47.3769, lon: 8.5417, alt: 408 };

/// Polls pred() every 10 ms until it returns something truthy.
export async function until(pred, what, ms = 20000) {
  const end = Date.now() + ms;
  let last;
  for (;;) {
    try {
      last = await pred();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    if (Date.now() > end) throw new Error(`timed out waiting for ${what} (last: ${last instanceof Error ? last.message : JSON.stringify(last)})`);
    await new Promise((r) => setTimeout(r, 10));
  }
}

/// `unisat sense` as a child process: sense(line) -> the scan line with detections.
export function startSensor(args) {
  const proc = spawn(process.env.UNISAT_BINARY, ['sense', ...args], { stdio: ['pipe', 'pipe', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  const lines = createInterface({ input: proc.stdout });
  const waiting = [];
  lines.on('line', (l) => waiting.shift()?.resolve(JSON.parse(l)));
  proc.on('exit', (code) => {
    for (const w of waiting.splice(0)) w.reject(new Error(`unisat sense exited with ${code}: ${log}`));
  });
  return {
    sense(line) {
      return new Promise((resolve, reject) => {
        waiting.push({ resolve, reject });
        proc.stdin.write(JSON.stringify(line) + '\n');
      });
    },
    async stop() {
      proc.stdin.end();
      if (proc.exitCode === null) await new Promise((r) => proc.on('exit', r));
    },
  };
}

/// The bridge as the operator runs it, with short timeouts for the tests.
export function startBridge(server, mission) {
  const args = [join(here, '..', 'unisat-mavlink.mjs'), '--server', server.url, '--mission', mission, '--link-timeout', '1',
    '--poll-ms', '100', '--upload-timeout-ms', '300', '--upload-retries', '3'];
  const proc = spawn(process.execPath, args, { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  return {
    log: () => log,
    stop: () => stopProcess(proc),
  };
}

/// The live Base Config definition the server's own scenario holds, with an origin, a
/// link per aircraft on a free loopback port, and `agents` when a team flies it.
export async function liveBase(server, { duration, agents, seed = 3 }) {
  const { scenarios } = await server.api('GET', '/scenarios');
  const def = structuredClone(scenarios.find((s) => s.name === 'base').definition);
  for (const k of ['truth', 'random_start', 'random_clusters']) delete def[k];
  Object.assign(def, { name: 'live with autopilots', source: 'live', seed, duration, origin: ORIGIN });
  if (agents) {
    delete def.agent;
    def.agents = agents;
  }
  const names = agents ? agents.map((a) => a.name) : [null];
  def.autopilots = names.map((n) => ({ ...(n ? { agent: n } : {}), link: 'udpin://127.0.0.1:0', alt: 60 }));
  return def;
}

/// The aircraft's view on the mission's autopilot board.
export async function board(server, id, agent) {
  const b = await server.api('GET', `/missions/${id}/autopilot`);
  return agent === undefined ? b : b.aircraft.find((a) => a.agent === agent);
}

/// Distance (m) from p to the polyline pts within its first `maxAlong` metres (a path that
/// loops back, an orbit, passes near a point twice), and how far along it the nearest point lies.
export function onPolyline(p, pts, maxAlong = Infinity) {
  let best = { d: Infinity, along: 0 };
  let walked = 0;
  for (let i = 1; i < pts.length && walked <= maxAlong; ++i) {
    const [ax, ay] = pts[i - 1], [bx, by] = pts[i];
    const L = Math.hypot(bx - ax, by - ay);
    const uMax = L > 0 ? Math.min(1, (maxAlong - walked) / L) : 0;
    const u = L > 0 ? Math.max(0, Math.min(uMax, ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / (L * L))) : 0;
    const d = Math.hypot(p[0] - (ax + u * (bx - ax)), p[1] - (ay + u * (by - ay)));
    if (d < best.d) best = { d, along: walked + u * L };
    walked += L;
  }
  if (pts.length === 1) best = { d: Math.hypot(p[0] - pts[0][0], p[1] - pts[0][1]), along: 0 };
  let length = 0;
  for (let i = 1; i < pts.length; ++i) length += Math.hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]);
  return { ...best, length };
}
