// A simulated autopilot for the bridge's tests and for trying the bridge without a vehicle:
// an implementation of the vehicle's side of MAVLink written apart from the bridge (it shares
// only node-mavlink), answering the mission upload protocol as PX4 does and flying what it
// accepted.
//
// - HEARTBEAT every `heartbeatMs` (PX4: autopilot 12, quadrotor, custom mode AUTO.MISSION,
//   armed; ArduPilot: autopilot 3, copter mode Auto 3), GLOBAL_POSITION_INT after every
//   heartbeat and every advance().
// - Mission upload (PX4's MavlinkMissionManager): MISSION_COUNT starts a transfer, the vehicle
//   asks for every item in order with MISSION_REQUEST_INT and asks again after `retryMs`
//   without the item (PX4's retry; `retry: false` leaves the retry to the ground station), a
//   wrong seq is asked for again, an unsupported frame or command is refused with MISSION_ACK
//   UNSUPPORTED_FRAME / UNSUPPORTED, and the last item is answered with MISSION_ACK ACCEPTED,
//   the new mission then flown from its first item (ArduPilot: item 0 is home, flown from 1).
//   Faults for tests: `dropRequests: {seq: times}` loses that many of its requests for seq,
//   `rejectItem: {seq, result}` refuses that item once with that MAV_MISSION_RESULT.
// - Flight: advance(dt_s) flies toward the current item at `speedMps` in a straight line on
//   a sphere of the WGS84 mean radius (its own geometry, not the server's), takes the next
//   item within the step, and holds at the last one.
// - setLinkDown(true): nothing is sent or read until setLinkDown(false), as a link lost.
//
// As a program: node server/mavlink/sim/autopilot.mjs --link udpout://127.0.0.1:14550 --lat 47.3
//   --lon 8.5 [--alt-rel 60] [--speed 10] [--autopilot px4|ardupilot] [--rate 1]
import dgram from 'node:dgram';
import { EventEmitter } from 'node:events';
import net from 'node:net';
import { PassThrough } from 'node:stream';
import { fileURLToPath } from 'node:url';
import mavlink from 'node-mavlink';

const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = mavlink;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const R_EARTH_M = 6371008.8;
const PX4_AUTO_MISSION = ((4 << 16) | (4 << 24)) >>> 0;
const COPTER_AUTO = 3;

const toRad = (d) => (d * Math.PI) / 180;
const toDeg = (r) => (r * 180) / Math.PI;

/// Great-circle distance (m) and initial bearing (rad) from a to b ({lat, lon} degrees).
function course(a, b) {
  const p1 = toRad(a.lat), p2 = toRad(b.lat), dl = toRad(b.lon - a.lon);
  const h = Math.sin((p2 - p1) / 2) ** 2 + Math.cos(p1) * Math.cos(p2) * Math.sin(dl / 2) ** 2;
  const d = 2 * R_EARTH_M * Math.asin(Math.min(1, Math.sqrt(h)));
  const bearing = Math.atan2(Math.sin(dl) * Math.cos(p2), Math.cos(p1) * Math.sin(p2) - Math.sin(p1) * Math.cos(p2) * Math.cos(dl));
  return { d, bearing };
}

/// The point d metres from a along bearing (rad).
function travel(a, bearing, d) {
  const p1 = toRad(a.lat), l1 = toRad(a.lon), s = d / R_EARTH_M;
  const p2 = Math.asin(Math.sin(p1) * Math.cos(s) + Math.cos(p1) * Math.sin(s) * Math.cos(bearing));
  const l2 = l1 + Math.atan2(Math.sin(bearing) * Math.sin(s) * Math.cos(p1), Math.cos(s) - Math.sin(p1) * Math.sin(p2));
  return { lat: toDeg(p2), lon: toDeg(l2) };
}

export class SimAutopilot extends EventEmitter {
  /// opts: {link (udpout://, udpin:// or tcpin:// HOST:PORT), lat, lon, altMsl (default 400),
  /// altRel (60), speedMps (10), autopilot ('px4' | 'ardupilot'), sysid (1), heartbeatMs (500),
  /// retry (true), retryMs (250), transferTimeoutMs (5000), dropRequests, rejectItem}.
  constructor(opts) {
    super();
    this.o = { altMsl: 400, altRel: 60, speedMps: 10, autopilot: 'px4', sysid: 1, heartbeatMs: 500, retry: true,
      retryMs: 250, transferTimeoutMs: 5000, dropRequests: {}, rejectItem: null, ...opts };
    this.pos = { lat: this.o.lat, lon: this.o.lon };
    this.heading = 0;
    this.mission = [];     // accepted items {lat, lon, alt}
    this.current = 0;
    this.reached = [];     // seq of every item reached, in order
    this.received = [];    // names of every message read from the link
    this.uploads = [];     // every accepted mission, as items
    this.acks = [];        // every MISSION_ACK sent: the result names
    this.requests = 0;     // MISSION_REQUEST_INTs sent (lost ones included)
    this.linkDown = false;
    this.transfer = null;
    this.bootMs = Date.now();
    this.protocol = new MavLinkProtocolV2(this.o.sysid, 1);
    this.seq = 0;
    this.peers = new Map();
  }

  // -- transport (its own: udpout, udpin, tcpin) --
  async start() {
    const m = /^(udpin|udpout|tcpin):\/\/([0-9.]+|localhost):(\d+)$/.exec(this.o.link);
    if (!m) throw new Error(`sim: link ${this.o.link} is not udpin://, udpout:// or tcpin:// HOST:PORT`);
    const [, scheme, host, port] = m;
    const input = new PassThrough();
    input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', (p) => {
      const cls = REGISTRY[p.header.msgid];
      if (cls && !this.linkDown) this.onMessage(cls.MSG_NAME, p.protocol.data(p.payload, cls), p.header.sysid, p.header.compid);
    });
    if (scheme === 'tcpin') {
      this.clients = new Set();
      this.server = net.createServer((s) => {
        this.clients.add(s);
        s.on('data', (b) => input.write(b));
        s.on('error', () => {});
        s.on('close', () => this.clients.delete(s));
      });
      await new Promise((r) => this.server.listen(Number(port), host, r));
      this.port = this.server.address().port;
    } else {
      this.udp = dgram.createSocket('udp4');
      this.udp.on('message', (b, rinfo) => {
        if (scheme === 'udpin') this.peers.set(`${rinfo.address}:${rinfo.port}`, rinfo);
        input.write(b);
      });
      await new Promise((r) => (scheme === 'udpin' ? this.udp.bind(Number(port), host, r) : this.udp.bind(0, '127.0.0.1', r)));
      if (scheme === 'udpout') this.peers.set('out', { address: host, port: Number(port) });
      this.port = this.udp.address().port;
    }
    this.input = input;
    this.hbTimer = setInterval(() => { this.sendHeartbeat(); this.sendPosition(); }, this.o.heartbeatMs);
    this.sendHeartbeat();
    this.sendPosition();
  }

  async stop() {
    clearInterval(this.hbTimer);
    clearInterval(this.runTimer);
    this.endTransfer();
    if (this.udp) await new Promise((r) => this.udp.close(r));
    if (this.server) {
      for (const c of this.clients) c.destroy();
      await new Promise((r) => this.server.close(r));
    }
    this.input?.end();
  }

  send(msg) {
    if (this.linkDown) return;
    const frame = this.protocol.serialize(msg, this.seq);
    this.seq = (this.seq + 1) & 255;
    if (this.udp) for (const p of this.peers.values()) this.udp.send(frame, p.port, p.address);
    if (this.clients) for (const c of this.clients) c.write(frame);
  }

  /// A udpout link sends to another port from now on (a ground station that moved).
  retarget(host, port) { this.peers.set('out', { address: host, port }); }

  setLinkDown(down) {
    this.linkDown = down;
    if (down) this.endTransfer();
  }

  // -- what it sends --
  sendHeartbeat() {
    const hb = new minimal.Heartbeat();
    hb.type = minimal.MavType.QUADROTOR;
    const px4 = this.o.autopilot === 'px4';
    hb.autopilot = px4 ? minimal.MavAutopilot.PX4 : minimal.MavAutopilot.ARDUPILOTMEGA;
    hb.baseMode = minimal.MavModeFlag.CUSTOM_MODE_ENABLED | minimal.MavModeFlag.SAFETY_ARMED | minimal.MavModeFlag.AUTO_ENABLED;
    hb.customMode = px4 ? PX4_AUTO_MISSION : COPTER_AUTO;
    hb.systemStatus = minimal.MavState.ACTIVE;
    hb.mavlinkVersion = 3;
    this.send(hb);
  }

  sendPosition() {
    const p = new common.GlobalPositionInt();
    p.timeBootMs = (Date.now() - this.bootMs) >>> 0;
    p.lat = Math.round(this.pos.lat * 1e7);
    p.lon = Math.round(this.pos.lon * 1e7);
    p.alt = Math.round((this.o.altMsl + this.o.altRel) * 1000);
    p.relativeAlt = Math.round(this.o.altRel * 1000);
    p.vx = 0;
    p.vy = 0;
    p.vz = 0;
    p.hdg = Math.round(((this.heading % 360) + 360) % 360 * 100) % 36000;
    this.send(p);
  }

  ack(partner, type) {
    const a = new common.MissionAck();
    a.targetSystem = partner.sysid;
    a.targetComponent = partner.compid;
    a.type = type;
    a.missionType = common.MavMissionType.MISSION;
    this.acks.push(common.MavMissionResult[type]);
    this.send(a);
  }

  request(seq) {
    const t = this.transfer;
    ++this.requests;
    clearTimeout(t.retry);
    if (this.o.retry) t.retry = setTimeout(() => this.transfer === t && this.request(t.expected), this.o.retryMs);
    const drops = this.o.dropRequests[seq] ?? 0;
    if (drops > 0) {
      this.o.dropRequests[seq] = drops - 1;
      return;  // lost on the way
    }
    const r = new common.MissionRequestInt();
    r.targetSystem = t.partner.sysid;
    r.targetComponent = t.partner.compid;
    r.seq = seq;
    r.missionType = common.MavMissionType.MISSION;
    this.send(r);
  }

  endTransfer() {
    if (!this.transfer) return;
    clearTimeout(this.transfer.retry);
    clearTimeout(this.transfer.timeout);
    this.transfer = null;
  }

  // -- what it reads --
  onMessage(name, data, sysid, compid) {
    this.received.push(name);
    const forUs = data.targetSystem === undefined || data.targetSystem === this.o.sysid;
    if (!forUs || (data.missionType ?? 0) !== common.MavMissionType.MISSION) return;
    const partner = { sysid, compid };
    if (name === 'MISSION_COUNT') {
      this.endTransfer();
      if (data.count === 0) {
        this.commit([]);
        return this.ack(partner, common.MavMissionResult.ACCEPTED);
      }
      this.transfer = { partner, count: data.count, expected: 0, items: [] };
      const t = this.transfer;
      t.timeout = setTimeout(() => this.transfer === t && this.endTransfer(), this.o.transferTimeoutMs);
      this.request(0);
    } else if (name === 'MISSION_ITEM_INT' && this.transfer && sysid === this.transfer.partner.sysid) {
      const t = this.transfer;
      if (data.seq !== t.expected) return this.request(t.expected);  // PX4 asks for the one it needs
      const reject = this.o.rejectItem;
      let result = null;
      if (reject && reject.seq === data.seq) {
        result = common.MavMissionResult[reject.result];
        this.o.rejectItem = null;
      } else if (![common.MavFrame.GLOBAL_RELATIVE_ALT_INT, common.MavFrame.GLOBAL_INT, common.MavFrame.GLOBAL].includes(data.frame)) {
        result = common.MavMissionResult.UNSUPPORTED_FRAME;
      } else if (data.command !== common.MavCmd.NAV_WAYPOINT) {
        result = common.MavMissionResult.UNSUPPORTED;
      }
      if (result !== null) {
        this.endTransfer();
        return this.ack(partner, result);
      }
      t.items.push({ lat: data.x / 1e7, lon: data.y / 1e7, alt: data.z, frame: data.frame });
      t.expected += 1;
      if (t.expected < t.count) return this.request(t.expected);
      this.endTransfer();
      this.commit(t.items);
      this.ack(partner, common.MavMissionResult.ACCEPTED);
    }
  }

  commit(items) {
    this.mission = items;
    this.current = this.o.autopilot === 'ardupilot' ? Math.min(1, items.length) : 0;
    this.uploads.push(items);
    this.emit('mission', items);
  }

  /// The items it flies (ArduPilot's item 0 is home, not flown).
  flown() { return this.o.autopilot === 'ardupilot' ? this.mission.slice(1) : this.mission; }

  /// Flies dt_s seconds of the mission at its speed, then reports its position.
  advance(dtS) {
    let left = this.o.speedMps * dtS;
    while (left > 1e-9 && this.current < this.mission.length) {
      const target = this.mission[this.current];
      const { d, bearing } = course(this.pos, target);
      if (d > 1e-6) this.heading = toDeg(bearing);
      if (d <= left) {
        this.pos = { lat: target.lat, lon: target.lon };
        left -= d;
        this.reached.push(this.current);
        const r = new common.MissionItemReached();
        r.seq = this.current;
        this.send(r);
        this.current += 1;
      } else {
        this.pos = travel(this.pos, bearing, left);
        left = 0;
      }
    }
    this.sendPosition();
  }

  /// Runs on its own: advance(rate x 0.1 s) every 100 ms.
  run(rate = 1) { this.runTimer = setInterval(() => this.advance(0.1 * rate), 100); }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  const a = process.argv.slice(2);
  const get = (k, d) => (a.includes(k) ? a[a.indexOf(k) + 1] : d);
  if (!get('--link') || get('--lat') === undefined || get('--lon') === undefined) {
    console.error('usage: autopilot.mjs --link udpout://HOST:PORT|udpin://HOST:PORT|tcpin://HOST:PORT --lat LAT --lon LON ' +
      '[--alt-msl 400] [--alt-rel 60] [--speed 10] [--autopilot px4|ardupilot] [--rate 1]');
    process.exit(2);
  }
  const sim = new SimAutopilot({ link: get('--link'), lat: Number(get('--lat')), lon: Number(get('--lon')),
    altMsl: Number(get('--alt-msl', 400)), altRel: Number(get('--alt-rel', 60)), speedMps: Number(get('--speed', 10)),
    autopilot: get('--autopilot', 'px4') });
  sim.on('mission', (items) => console.error(`sim: accepted a mission of ${items.length} items`));
  await sim.start();
  sim.run(Number(get('--rate', 1)));
  console.error(`sim: ${sim.o.autopilot} on ${sim.o.link}`);
}
