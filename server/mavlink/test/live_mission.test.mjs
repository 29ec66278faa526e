// A live Base Config mission flown by a simulated PX4 through the real bridge, to its end:
// the autopilot reports its position over MAVLink, the detector (`unisat sense`: the
// engine's ground truth and sensor for the same seed) posts a scan from where it is at every
// tick, the server plans, and the bridge uploads each new plan as a MAVLink mission that the
// autopilot then flies at the aircraft's speed. On the way: a lost MISSION_REQUEST_INT in the
// first upload, an item the autopilot refuses (the ACK's error on the board), and the link
// dropped for a while (the aircraft lost, no upload; back, the plan in force uploaded again).
// The operator's switch comes first: no upload before "follow the plan" is on. The vehicle
// never gets a command, a mode change, arming or a takeoff.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { ORIGIN, SimAutopilot, board, enuFrame, liveBase, onPolyline, startBridge, startSensor, startServer, until } from './live_harness.mjs';

const DURATION = 500;
const DROP_AT = 200, BACK_AT = 232;   // the link is down from DROP_AT to BACK_AT
const REFUSE_AT = 100;                // the autopilot refuses the plan of t=100

let server, bridge, sim, sensor;
after(async () => {
  await sensor?.stop();
  await sim?.stop();
  await bridge?.stop();
  await server?.stop();
});

test('a live mission searches Base Config to its end with a simulated PX4 on a MAVLink link that drops', { timeout: 280000 }, async () => {
  server = await startServer();
  const def = await liveBase(server, { duration: DURATION });
  const { id } = await server.api('POST', '/missions', def);
  const stored = await server.api('GET', `/missions/${id}/definition`);
  assert.deepEqual(stored.autopilots, [{ agent: 'uav1', link: 'udpin://127.0.0.1:0', alt: 60 }]);
  await server.api('POST', `/missions/${id}/start`);
  const dt = stored.motion.dt;
  const speed = stored.agent.speed;
  const frame = enuFrame(ORIGIN);

  bridge = startBridge(server, id);
  const listening = (await until(async () => (await board(server, id, 'uav1')).bridge?.listening, 'the bridge listening')).split(':');
  const home = frame.fromPlane(stored.agent.start);
  sim = new SimAutopilot({ link: `udpout://127.0.0.1:${listening.at(-1)}`, lat: home.lat, lon: home.lon, altMsl: ORIGIN.alt,
    altRel: 60, speedMps: speed, heartbeatMs: 200, retry: false, dropRequests: { 1: 1 } });
  await sim.start();
  const up = await until(async () => {
    const a = await board(server, id, 'uav1');
    return a.state === 'up' && a.bridge.vehicle && a.pose && a;
  }, 'the link up with the vehicle and its pose');
  assert.deepEqual(up.bridge.vehicle, { system: 1, component: 1, autopilot: 'px4', type: 2, mode: 'Mission', mission_mode: true, armed: true });
  assert.ok(Math.abs(up.pose.x - stored.agent.start[0]) < 0.01 && Math.abs(up.pose.y - stored.agent.start[1]) < 0.01, JSON.stringify(up.pose));
  assert.equal(up.follow, false, 'the autopilot does not follow until the operator says so');

  sensor = startSensor(['--scenario', 'base', '--seed', '3', '--truth']);
  const here = () => frame.toPlane(sim.pos.lat, sim.pos.lon);
  const plans = [];       // {t, from, waypoints (local), uploaded: bool}
  let detections = 0;
  let lostSeen = false;
  const upload = async (t) => until(async () => {
    const b = await board(server, id, 'uav1');
    const u = b.bridge.upload;
    return u?.planned_at === t && u.state !== 'sending' && b;
  }, `the upload of the plan of t=${t}`);
  for (let t = 0; t < DURATION; ++t) {
    if (t === DROP_AT) {
      sim.setLinkDown(true);
      await until(async () => (await board(server, id, 'uav1')).state === 'lost', 'the link lost');
      lostSeen = true;
    }
    if (t === BACK_AT) {
      const before = sim.uploads.length;
      sim.setLinkDown(false);
      const a = await until(async () => {
        const b = await board(server, id, 'uav1');
        return b.state === 'up' && b.bridge.upload?.state === 'accepted' && b.bridge.upload.planned_at === 230 && b;
      }, 'the link back and the plan in force (t=230) uploaded again');
      assert.equal(a.bridge.upload.items, plans.at(-1).waypoints.length || 1);
      assert.equal(sim.uploads.length, before + 1);
      Object.assign(plans.at(-1), { uploaded: true, flownFrom: t });
    }
    if (t === REFUSE_AT) sim.o.rejectItem = { seq: 0, result: 'DENIED' };
    const [x, y] = here();
    const line = await sensor.sense({ t, agent: { x, y } });
    delete line.truth;
    detections += line.detections.length;
    const { tick } = await server.api('POST', `/missions/${id}/scans`, line);
    assert.equal(tick.t, t);
    if (tick.replanned) {
      const p = { t, from: tick.plan.from, waypoints: tick.plan.waypoints, uploaded: false, flownFrom: t };
      plans.push(p);
      const down = t >= DROP_AT && t < BACK_AT;
      if (t === 0) {
        // Before the operator's switch nothing goes up; after it, the plan in force does, with
        // the first MISSION_REQUEST_INT lost on the way (the bridge sends its item again).
        await new Promise((r) => setTimeout(r, 500));
        assert.equal(sim.uploads.length, 0);
        assert.equal((await board(server, id, 'uav1')).bridge.upload, undefined);
        const on = await server.api('PUT', `/missions/${id}/autopilot/uav1`, { follow: true });
        assert.equal(on.follow, true);
      }
      if (down) {
        // No upload while the link is down: the board still shows the last one before it.
        await new Promise((r) => setTimeout(r, 300));
        const a = await board(server, id, 'uav1');
        assert.equal(a.state, 'lost');
        assert.ok(a.bridge.upload.planned_at < DROP_AT, JSON.stringify(a.bridge.upload));
      } else {
        const a = await upload(t);
        if (t === REFUSE_AT) {
          assert.equal(a.bridge.upload.state, 'failed');
          assert.equal(a.bridge.upload.error, 'MAV_MISSION_DENIED', 'the ACK\'s error on the board');
        } else {
          assert.equal(a.bridge.upload.state, 'accepted', JSON.stringify(a.bridge.upload));
          if (t === 0) assert.ok(a.bridge.upload.resent >= 1, 'the lost request was made up for');
          p.uploaded = true;
        }
      }
    }
    sim.advance(dt);
  }
  const m = await server.api('GET', `/missions/${id}`);
  assert.equal(m.state, 'finished');
  assert.ok(lostSeen);
  assert.ok(detections > 0, 'the sensor saw something');

  // Every plan the autopilot took was flown: one replan interval later the aircraft is on the
  // uploaded path (from, then the waypoints) at the distance its speed covers, within 1 m.
  const ticks = [];
  for (let from = 0; ; ) {
    const page = await server.api('GET', `/missions/${id}/ticks?from=${from}&limit=1000`);
    ticks.push(...page.ticks);
    if (page.next === null) break;
    from = page.next;
  }
  assert.equal(ticks.length, DURATION);
  let checked = 0;
  for (const p of plans.filter((q) => q.uploaded)) {
    const later = ticks[p.t + 10];
    if (!later) continue;
    // From where the aircraft was when the plan went up (the plan's `from`, or where the link
    // came back), along the uploaded waypoints.
    const start = ticks[p.flownFrom].agent;
    const path = [[start.x, start.y], ...(p.waypoints.length ? p.waypoints : [p.from])];
    const steps = p.t + 10 - p.flownFrom;
    const at = onPolyline([later.agent.x, later.agent.y], path, steps * speed * dt + 5);
    assert.ok(at.d < 1, `t=${p.t + 10}: ${at.d.toFixed(2)} m off the plan of t=${p.t}`);
    assert.ok(Math.abs(at.along - Math.min(steps * speed * dt, at.length)) < 1,
      `t=${p.t + 10}: ${at.along.toFixed(1)} m along the plan of t=${p.t} (${steps} steps)`);
    ++checked;
  }
  assert.ok(checked >= 40, `${checked} plans flown and checked`);
  // One accepted upload per plan taken, none for the refused one or those made while the link
  // was down.
  assert.equal(sim.uploads.length, plans.filter((q) => q.uploaded).length, 'one accepted upload per plan taken');
  // The vehicle got the mission protocol and the bridge's heartbeat, nothing else.
  assert.deepEqual([...new Set(sim.received)].sort(), ['HEARTBEAT', 'MISSION_COUNT', 'MISSION_ITEM_INT']);
  // The mission found objects with the autopilot flying it.
  const last = ticks.at(-1);
  assert.ok(last.estimates.some((e) => e.kind === 'gm'), 'found tracks at the end');
});
