// The bridge's MAVLink side against the simulated autopilot (server/mavlink/sim/autopilot.mjs, an
// implementation of the vehicle's side written apart from the bridge): links of each kind on
// loopback, the vehicle's state from HEARTBEAT and GLOBAL_POSITION_INT, and the mission
// upload as PX4 answers it, with a lost MISSION_REQUEST_INT (recovered by the vehicle's retry
// and by the bridge's), a refused item, a vehicle that does not answer, and the flight of
// what was accepted.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Link, parseLinkUrl } from '../src/link.mjs';
import { uploadMission } from '../src/mission_upload.mjs';
import { Vehicle } from '../src/vehicle.mjs';
import { SimAutopilot } from '../sim/autopilot.mjs';

const SELF = 246;
const until = async (pred, what, ms = 5000) => {
  const end = Date.now() + ms;
  for (;;) {
    const v = await pred();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 10));
  }
};

// A bridge-side link listening on a free loopback port and a simulated PX4 sending to it.
async function pair(simOpts = {}) {
  const link = new Link('udpin://127.0.0.1:0');
  await link.ready;
  const port = Number(link.bound.split(':').at(-1));
  const vehicle = new Vehicle();
  link.on('message', (m) => vehicle.take(m));
  const sim = new SimAutopilot({ link: `udpout://127.0.0.1:${port}`, lat: 47.3, lon: 8.5, heartbeatMs: 100, ...simOpts });
  await sim.start();
  await until(() => vehicle.target() && vehicle.position, 'the vehicle heard');
  return { link, vehicle, sim, async close() { await sim.stop(); await link.close(); } };
}

const ITEMS = [
  { lat: 47.3001, lon: 8.5, alt: 60 },
  { lat: 47.3001, lon: 8.5002, alt: 60 },
  { lat: 47.3003, lon: 8.5002, alt: 60 },
  { lat: 47.3003, lon: 8.5004, alt: 60 },
];
const FAST = { timeoutMs: 200, retries: 3 };

const sameItems = (got, want) => {
  assert.equal(got.length, want.length);
  got.forEach((g, i) => {
    assert.ok(Math.abs(g.lat - want[i].lat) < 1e-7 && Math.abs(g.lon - want[i].lon) < 1e-7, `item ${i}: ${JSON.stringify(g)}`);
    assert.equal(g.alt, want[i].alt);
    assert.equal(g.frame, 6, 'MAV_FRAME_GLOBAL_RELATIVE_ALT_INT');
  });
};

test('link URLs: the kinds QGroundControl and mavlink-router offer, and what is refused', () => {
  assert.deepEqual(parseLinkUrl('udpin://0.0.0.0:14550'), { scheme: 'udpin', host: '0.0.0.0', port: 14550 });
  assert.deepEqual(parseLinkUrl('udpout://127.0.0.1:14540'), { scheme: 'udpout', host: '127.0.0.1', port: 14540 });
  assert.deepEqual(parseLinkUrl('tcp://localhost:5760'), { scheme: 'tcpout', host: 'localhost', port: 5760 });
  assert.deepEqual(parseLinkUrl('tcpin://[::1]:5760'), { scheme: 'tcpin', host: '::1', port: 5760 });
  assert.deepEqual(parseLinkUrl('serial:///dev/ttyACM0:57600'), { scheme: 'serial', path: '/dev/ttyACM0', baud: 57600 });
  assert.throws(() => parseLinkUrl('udp://1.2.3.4:14550'), /a link is udpin:/);
  assert.throws(() => parseLinkUrl('udpin://0.0.0.0:70000'), /port 70000 is not in 0..65535/);
  assert.throws(() => parseLinkUrl('udpout://127.0.0.1:0'), /port 0 is not in 1..65535/);
  assert.throws(() => parseLinkUrl('serial:///dev/ttyUSB0:1234'), /baud 1234 is not one of/);
});

test('HEARTBEAT and GLOBAL_POSITION_INT: the vehicle, its mode, armed, its position and heading', async () => {
  const p = await pair();
  try {
    assert.deepEqual(p.vehicle.target(), { sysid: 1, compid: 1 });
    assert.equal(p.vehicle.heartbeat.autopilot, 'px4');
    assert.equal(p.vehicle.heartbeat.mode, 'Mission');
    assert.equal(p.vehicle.heartbeat.mission_mode, true);
    assert.equal(p.vehicle.heartbeat.armed, true);
    assert.ok(Math.abs(p.vehicle.position.lat - 47.3) < 1e-7 && Math.abs(p.vehicle.position.lon - 8.5) < 1e-7);
    assert.equal(p.vehicle.position.alt_rel, 60);
    assert.equal(p.vehicle.position.alt_msl, 460);
  } finally {
    await p.close();
  }
});

test('a mission upload is accepted, and the vehicle flies the items in order', async () => {
  const p = await pair();
  try {
    const r = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS, FAST);
    assert.deepEqual(r, { ok: true, items: 4, resent: 0 });
    sameItems(p.sim.uploads.at(-1), ITEMS);
    assert.deepEqual(p.sim.acks, ['ACCEPTED']);
    for (let k = 0; k < 20; ++k) p.sim.advance(1);
    assert.deepEqual(p.sim.reached, [0, 1, 2, 3]);
    await until(() => Math.abs(p.vehicle.position.lat - 47.3003) < 1e-7 && Math.abs(p.vehicle.position.lon - 8.5004) < 1e-7,
      'the position at the last item');
    // What the vehicle read: the bridge's upload only (no command, no mode change).
    assert.deepEqual([...new Set(p.sim.received)].sort(), ['MISSION_COUNT', 'MISSION_ITEM_INT']);
  } finally {
    await p.close();
  }
});

test('a lost MISSION_REQUEST_INT: PX4 asks again, and the upload completes', async () => {
  const p = await pair({ dropRequests: { 2: 1 } });
  try {
    const r = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS, { timeoutMs: 1500, retries: 3 });
    assert.equal(r.ok, true);
    assert.equal(r.resent, 0, 'the vehicle retried before the bridge timed out');
    assert.equal(p.sim.requests, 5, 'four requests and the one sent again');
    sameItems(p.sim.uploads.at(-1), ITEMS);
  } finally {
    await p.close();
  }
});

test('a lost MISSION_REQUEST_INT to a vehicle that does not retry: the bridge sends its last message again', async () => {
  const p = await pair({ retry: false, dropRequests: { 0: 1, 3: 2 } });
  try {
    const r = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS, FAST);
    assert.equal(r.ok, true, r.error);
    assert.equal(r.resent, 3, 'MISSION_COUNT once, item 2 twice');
    assert.equal(p.sim.received.filter((n) => n === 'MISSION_COUNT').length, 2);
    sameItems(p.sim.uploads.at(-1), ITEMS);
  } finally {
    await p.close();
  }
});

test('a refused item: the upload fails with the vehicle\'s MISSION_ACK error and its mission is unchanged', async () => {
  const p = await pair({ rejectItem: { seq: 1, result: 'INVALID_PARAM5_X' } });
  try {
    const first = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS.slice(0, 2), FAST);
    assert.deepEqual(first, { ok: false, error: 'MAV_MISSION_INVALID_PARAM5_X', items: 2, resent: 0 });
    assert.equal(p.sim.uploads.length, 0, 'nothing was accepted');
    assert.deepEqual(p.sim.acks, ['INVALID_PARAM5_X']);
    const again = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS, FAST);
    assert.equal(again.ok, true);
    sameItems(p.sim.uploads.at(-1), ITEMS);
  } finally {
    await p.close();
  }
});

test('a vehicle that stops answering: the upload fails with "no answer" after its retries', async () => {
  const p = await pair();
  try {
    p.sim.setLinkDown(true);
    const r = await uploadMission(p.link, p.vehicle.target(), SELF, ITEMS, FAST);
    assert.equal(r.ok, false);
    assert.equal(r.error, 'no answer from the vehicle to MISSION_COUNT 4 after 4 tries');
    assert.equal(r.resent, 3);
  } finally {
    await p.close();
  }
});

test('TCP and UDP the other way: the bridge connects to a vehicle that listens', async () => {
  for (const [simLink, bridgeLink] of [['tcpin://127.0.0.1:0', 'tcpout'], ['udpin://127.0.0.1:0', 'udpout']]) {
    const sim = new SimAutopilot({ link: simLink, lat: -33.9, lon: 151.2, heartbeatMs: 100 });
    await sim.start();
    const link = new Link(`${bridgeLink}://127.0.0.1:${sim.port}`);
    await link.ready;
    const vehicle = new Vehicle();
    link.on('message', (m) => vehicle.take(m));
    try {
      if (bridgeLink === 'udpout') {
        // A listening vehicle learns the bridge's address from what the bridge sends first.
        const { minimal } = await import('../src/mavlink_io.mjs');
        const hb = new minimal.Heartbeat();
        hb.type = minimal.MavType.ONBOARD_CONTROLLER;
        hb.autopilot = minimal.MavAutopilot.INVALID;
        link.send(hb);
      }
      await until(() => vehicle.target() && vehicle.position, `the vehicle over ${bridgeLink}`);
      const r = await uploadMission(link, vehicle.target(), SELF, ITEMS, FAST);
      assert.equal(r.ok, true, `${bridgeLink}: ${r.error}`);
      sameItems(sim.uploads.at(-1), ITEMS);
    } finally {
      await link.close();
      await sim.stop();
    }
  }
});
