// A live team of two on two MAVLink links: a simulated PX4 and a simulated ArduPilot, each on its own link,
// the plans in force uploaded to each, the right plan to the right aircraft. When one
// aircraft's detector says nothing for a few ticks, its autopilot's pose (not a scan: no
// filter update) is where the next tick has it. When one link drops, that aircraft is silent
// at the next plan although its detector still scans, and nothing is uploaded to it; when the
// link is back, the plan in force goes up again and the aircraft counts again. The poses and
// lost links are stored with the scans: a server stopped mid-mission resumes it (its check
// of every stored tick passes) and the mission ends.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { ORIGIN, SimAutopilot, board, enuFrame, liveBase, startBridge, startSensor, startServer, until } from './live_harness.mjs';

const TEAM = [
  { name: 'alpha', start: [300, 400], speed: 10, headings: 12 },
  { name: 'bravo', start: [900, 850], speed: 10, headings: 12 },
];
const DURATION = 70;
const QUIET = [3, 8];          // alpha's detector says nothing in [3, 8), while it flies its first plan
const DROP = [12, 35];         // bravo's link is down in [12, 35)
const STOP_AT = 50;            // the server is stopped before this tick and started again

const dir = mkdtempSync(join(tmpdir(), 'unisat-team-'));
const live = [];
after(async () => {
  for (const x of live.reverse()) await x.stop();
  rmSync(dir, { recursive: true, force: true });
});

test('a team of two on two links: each its own plan, a pose without a scan, a lost link silent, resumed after a restart', { timeout: 280000 }, async () => {
  let server = await startServer({ db: join(dir, 'unisat.db') });
  const def = await liveBase(server, { duration: DURATION, agents: TEAM });
  const { scenarios } = await server.api('GET', '/scenarios');
  const scenario = { ...structuredClone(scenarios.find((s) => s.name === 'base').definition), agents: TEAM, duration: DURATION };
  delete scenario.agent;
  writeFileSync(join(dir, 'team.json'), JSON.stringify(scenario));
  const { id } = await server.api('POST', '/missions', def);
  await server.api('POST', `/missions/${id}/start`);
  const frame = enuFrame(ORIGIN);

  let bridge = startBridge(server, id);
  const sims = {};
  for (const a of TEAM) {
    const listening = await until(async () => (await board(server, id, a.name)).bridge?.listening, `${a.name}'s link listening`);
    const home = frame.fromPlane(a.start);
    sims[a.name] = new SimAutopilot({ link: `udpout://127.0.0.1:${listening.split(':').at(-1)}`, lat: home.lat, lon: home.lon,
      altMsl: ORIGIN.alt, speedMps: a.speed, heartbeatMs: 200, sysid: a.name === 'alpha' ? 1 : 2,
      autopilot: a.name === 'alpha' ? 'px4' : 'ardupilot' });
    live.push(sims[a.name]);
    await sims[a.name].start();
  }
  await until(async () => (await board(server, id)).aircraft.every((a) => a.state === 'up'), 'both links up');
  for (const a of TEAM) await server.api('PUT', `/missions/${id}/autopilot/${a.name}`, { follow: true });
  const sensor = startSensor(['--scenario', join(dir, 'team.json'), '--seed', '3']);
  live.push(sensor);

  const at = (name) => frame.toPlane(sims[name].pos.lat, sims[name].pos.lon);
  const near = (p, q, tol) => Math.hypot(p[0] - q[0], p[1] - q[1]) < tol;
  const uploadOf = async (name, t) => until(async () => {
    const b = await board(server, id, name);
    return b.bridge.upload?.planned_at === t && b.bridge.upload.state !== 'sending' && b;
  }, `${name}'s upload of the plan of t=${t}`);
  const silentAt = {};
  let lastTickMs = 0;
  let lastScanned = null;
  let moved = 0;  // how far alpha's pose took it from its last scan
  for (let t = 0; t < DURATION; ++t) {
    if (t === DROP[0]) {
      sims.bravo.setLinkDown(true);
      await until(async () => (await board(server, id, 'bravo')).state === 'lost', "bravo's link lost");
    }
    if (t === DROP[1]) {
      sims.bravo.setLinkDown(false);
      await uploadOf('bravo', 30);  // the plan in force, again
    }
    if (t === STOP_AT) {
      // The server goes down mid-mission; the bridge follows it to the next one.
      await bridge.stop();
      await server.stop();
      server = await startServer({ db: join(dir, 'unisat.db') });
      assert.equal((await server.api('GET', `/missions/${id}`)).state, 'interrupted');
      const resumed = await server.api('POST', `/missions/${id}/resume`);
      assert.equal(resumed.state, 'running', 'every stored tick replayed to the same bytes, poses and lost links included');
      bridge = startBridge(server, id);
      // A new server: the links are configured again by the definition, the bridge listens
      // on new ports, and the operator turns follow on again.
      for (const a of TEAM) {
        const listening = await until(async () => (await board(server, id, a.name)).bridge?.listening, `${a.name}'s new link`);
        sims[a.name].retarget('127.0.0.1', Number(listening.split(':').at(-1)));
      }
      await until(async () => (await board(server, id)).aircraft.every((a) => a.state === 'up'), 'both links up again');
      for (const a of TEAM) await server.api('PUT', `/missions/${id}/autopilot/${a.name}`, { follow: true });
    }
    const quiet = t >= QUIET[0] && t < QUIET[1];
    if (quiet) {
      // Alpha's detector is quiet: the server knows where it is from its autopilot alone (a
      // pose posted since the last tick).
      const want = at('alpha');
      await until(async () => {
        const p = (await board(server, id, 'alpha')).pose;
        return p && Date.parse(p.at) > lastTickMs && near([p.x, p.y], want, 0.05);
      }, "alpha's pose on the board");
    }
    const scans = TEAM.filter((a) => !(quiet && a.name === 'alpha')).map((a) => {
      const [x, y] = at(a.name);
      return { agent: a.name, agent_pose: { x, y } };
    });
    const line = await sensor.sense({ t, scans });
    const { tick } = await server.api('POST', `/missions/${id}/scans`, line);
    lastTickMs = Date.now();
    assert.equal(tick.t, t);
    if (t === QUIET[0] - 1) lastScanned = [tick.agents[0].agent.x, tick.agents[0].agent.y];
    if (quiet) {
      moved = Math.max(moved, Math.hypot(tick.agents[0].agent.x - lastScanned[0], tick.agents[0].agent.y - lastScanned[1]));
      assert.equal(tick.agents[0].scanned, false);
      assert.ok(near([tick.agents[0].agent.x, tick.agents[0].agent.y], at('alpha'), 0.05), `t=${t}: alpha at its pose`);
    }
    if (tick.replanned) {
      silentAt[t] = tick.agents.map((a) => a.silent);
      for (const [i, a] of TEAM.entries()) {
        const down = a.name === 'bravo' && t >= DROP[0] && t < DROP[1];
        if (down) continue;
        const b = await uploadOf(a.name, t);
        assert.equal(b.bridge.upload.state, 'accepted');
        // The aircraft got its own plan: the board's waypoints, which are the tick's (bravo is
        // an ArduPilot: its item 0 is home, where it was, in MAV_FRAME_GLOBAL_INT).
        const sent = sims[a.name].uploads.at(-1);
        const items = a.name === 'bravo' ? sent.slice(1) : sent;
        if (a.name === 'bravo') {
          assert.equal(sent[0].frame, 5);
          assert.ok(near(frame.toPlane(sent[0].lat, sent[0].lon), at('bravo'), 0.05), `bravo's home item at t=${t}`);
        }
        const wps = tick.agents[i].plan.waypoints;
        assert.equal(items.length, wps.length || 1);
        wps.forEach((w, k) => assert.ok(near(frame.toPlane(items[k].lat, items[k].lon), w, 0.01), `${a.name} t=${t} item ${k}`));
      }
    }
    for (const s of Object.values(sims)) s.advance(1);
  }
  assert.equal((await server.api('GET', `/missions/${id}`)).state, 'finished');
  assert.ok(moved > 20, `alpha flew ${moved.toFixed(1)} m on its poses alone`);
  // Bravo silent at the plans made while its link was down (t = 20, 30), counted again after.
  assert.deepEqual(silentAt[10], [false, false]);
  assert.deepEqual(silentAt[20], [false, true]);
  assert.deepEqual(silentAt[30], [false, true]);
  assert.deepEqual(silentAt[40], [false, false]);
  // What was stored with the scans.
  const bundle = await server.api('GET', `/missions/${id}/export`);
  const scanOf = (t) => JSON.parse(JSON.stringify(bundle.scans.find((s) => s.t === t)));
  assert.deepEqual(scanOf(20).link_lost, ['bravo']);
  assert.equal(scanOf(40).link_lost, undefined);
  assert.deepEqual(scanOf(5).poses.map((p) => p.agent), ['alpha']);
  assert.deepEqual(scanOf(5).scans.map((s) => s.agent), ['bravo']);
  assert.equal(scanOf(10).poses, undefined);
  for (const s of Object.values(sims)) assert.deepEqual([...new Set(s.received)].sort(), ['HEARTBEAT', 'MISSION_COUNT', 'MISSION_ITEM_INT']);
  await bridge.stop();
  await server.stop();
});
