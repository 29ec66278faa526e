// One aircraft's MAVLink link as the bridge runs it: the link opened from the mission's
// configuration, the vehicle's state from what it sends, its pose posted to the server
// (POST /missions/{id}/pose: a pose, never a scan), its link state and last upload reported
// (POST .../autopilot/{agent}/report), and the plan in force uploaded as a MAVLink mission
// when the operator turned "follow the plan" on, the link is up, and the plan is one the
// vehicle does not have yet (a new plan, the link back after a loss, follow turned on again).
//
// What it sends the vehicle: HEARTBEAT (as an onboard controller, not a ground station, so
// the autopilot's ground-station-loss failsafe keeps watching the operator's own ground
// station) and the mission upload's MISSION_COUNT and MISSION_ITEM_INT. Never a command,
// a mode change, arming or a takeoff.
import { Link } from './link.mjs';
import { minimal, common } from './mavlink_io.mjs';
import { uploadMission } from './mission_upload.mjs';
import { Vehicle } from './vehicle.mjs';

export const AIRCRAFT_DEFAULTS = {
  linkTimeoutMs: 3000,  // no HEARTBEAT for this long: the link is lost
  poseIntervalMs: 200,  // at most one pose a 200 ms
  reportMs: 1000,       // a report at least every second, so the server knows the bridge is there
  heartbeatMs: 1000,    // our HEARTBEAT
  reopenMs: 2000,       // a link that could not be opened is tried again
  sysid: 246,
  compid: 190,          // MAV_COMP_ID_MISSIONPLANNER
  upload: {},           // mission_upload.mjs options (timeoutMs, retries)
};

export class AircraftLink {
  /// {api: ServerApi, mission: id, agent: name, link: URL, log: (text) => void, ...AIRCRAFT_DEFAULTS}
  constructor(o) {
    this.o = { ...AIRCRAFT_DEFAULTS, ...o };
    this.path = `/missions/${o.mission}`;
    this.state = 'waiting';
    this.error = null;
    this.vehicle = new Vehicle();
    this.follow = false;
    this.plan = null;
    this.uploading = false;
    this.uploaded = null;     // planned_at of the plan the vehicle has (or last refused)
    this.upload = null;       // the last upload, as reported
    this.lastPoseMs = 0;
    this.closed = false;
    this.timers = [];
    this.reporting = Promise.resolve();
  }

  log(text) { this.o.log?.(`${this.o.mission} ${this.o.agent}: ${text}`); }

  async start() {
    await this.openLink();
    this.timers.push(setInterval(() => this.watch(), 100));
    this.timers.push(setInterval(() => this.report(), this.o.reportMs));
    this.timers.push(setInterval(() => this.sendHeartbeat(), this.o.heartbeatMs));
    this.report();
  }

  async openLink() {
    if (this.closed) return;
    const link = new Link(this.o.link, { sysid: this.o.sysid, compid: this.o.compid });
    link.on('error', (text) => {
      this.error = text;
    });
    try {
      await link.ready;
    } catch (e) {
      this.error = `${this.o.link}: ${e.message}`;
      this.log(`cannot open the link: ${this.error}`);
      await link.close().catch(() => {});
      this.reopen = setTimeout(() => this.openLink(), this.o.reopenMs);
      this.report();
      return;
    }
    this.error = null;
    this.link = link;
    link.on('message', (m) => this.onMessage(m));
    this.log(`link open: ${link.bound ?? this.o.link}`);
    this.sendHeartbeat();
    this.report();
  }

  sendHeartbeat() {
    if (!this.link) return;
    const hb = new minimal.Heartbeat();
    hb.type = minimal.MavType.ONBOARD_CONTROLLER;
    hb.autopilot = minimal.MavAutopilot.INVALID;
    hb.baseMode = 0;
    hb.customMode = 0;
    hb.systemStatus = minimal.MavState.ACTIVE;
    hb.mavlinkVersion = 3;
    this.link.send(hb);
  }

  onMessage(m) {
    const what = this.vehicle.take(m);
    if (what === 'heartbeat' && this.state !== 'up') {
      const back = this.state === 'lost';
      this.state = 'up';
      this.log(back ? 'link back' : `vehicle ${this.vehicle.sysid} (${this.vehicle.heartbeat.autopilot}) heard`);
      if (back) this.uploaded = null;  // the plan in force goes up again
      this.report();
      this.maybeUpload();
    } else if (what === 'position') {
      const now = Date.now();
      if (now - this.lastPoseMs >= this.o.poseIntervalMs) {
        this.lastPoseMs = now;
        this.postPose();
      }
    }
  }

  watch() {
    if (this.state === 'up' && Date.now() - this.vehicle.lastHeartbeatMs > this.o.linkTimeoutMs) {
      this.state = 'lost';
      this.log(`link lost: no HEARTBEAT for ${this.o.linkTimeoutMs} ms; uploads stop`);
      this.report();
    }
  }

  async postPose() {
    const p = this.vehicle.position;
    if (!p || this.state !== 'up') return;
    const body = { agent: this.o.agent, position: { lat: p.lat, lon: p.lon, alt: p.alt_msl } };
    if (p.heading !== null) body.heading = p.heading % 360;
    try {
      await this.o.api.post(`${this.path}/pose`, body);
    } catch (e) {
      if (e.status !== 409) this.log(`pose not taken: ${e.message}`);  // 409: the mission is not running
    }
  }

  /// The report of what the bridge knows now (api/wire/autopilot_json.h).
  body() {
    const b = { link: this.state };
    if (this.link?.bound) b.listening = this.link.bound;
    if (this.error) b.error = this.error.slice(0, 300);
    const hb = this.vehicle.heartbeat;
    if (hb) {
      b.vehicle = { system: this.vehicle.sysid, component: this.vehicle.compid, autopilot: hb.autopilot, type: hb.type,
        mode: hb.mode, mission_mode: hb.mission_mode, armed: hb.armed };
    }
    if (this.upload) b.upload = this.upload;
    return b;
  }

  report() {
    if (this.closed) return this.reporting;
    // One report at a time, in order.
    this.reporting = this.reporting.then(async () => {
      try {
        await this.o.api.post(`${this.path}/autopilot/${encodeURIComponent(this.o.agent)}/report`, this.body());
      } catch (e) {
        if (!this.closed) this.log(`report not taken: ${e.message}`);
      }
    });
    return this.reporting;
  }

  /// The server's view of this aircraft (GET .../autopilot): the follow switch and the plan.
  update(view) {
    const was = this.follow;
    this.follow = view.follow === true;
    this.plan = view.plan ?? null;
    if (this.follow && !was) this.uploaded = null;  // turned on: the plan in force goes up now
    this.maybeUpload();
  }

  items() {
    const items = this.plan.waypoints.map((w) => ({ lat: w.lat, lon: w.lon, alt: this.plan.alt }));
    if (this.vehicle.heartbeat?.autopilot === 'ardupilot') {
      // ArduPilot's item 0 is its home position (it keeps its own): where the vehicle is now.
      const p = this.vehicle.position;
      items.unshift({ lat: p?.lat ?? items[0].lat, lon: p?.lon ?? items[0].lon, alt: p?.alt_msl ?? 0, frame: common.MavFrame.GLOBAL_INT });
    }
    return items;
  }

  async maybeUpload() {
    if (this.closed || this.uploading || !this.follow || this.state !== 'up' || !this.plan || !this.vehicle.target()) return;
    if (this.uploaded === this.plan.planned_at) return;
    const plan = this.plan;
    const items = this.items();
    this.uploading = true;
    this.upload = { planned_at: plan.planned_at, items: items.length, state: 'sending' };
    this.report();
    const r = await uploadMission(this.link, this.vehicle.target(), this.o.sysid, items, this.o.upload);
    this.uploading = false;
    if (this.closed) return;
    this.uploaded = plan.planned_at;
    this.upload = { planned_at: plan.planned_at, items: items.length, state: r.ok ? 'accepted' : 'failed', resent: r.resent };
    if (!r.ok) {
      this.upload.error = r.error;
      this.log(`upload of the plan of t=${plan.planned_at} failed: ${r.error}`);
      if (this.state === 'lost') this.uploaded = null;  // not the vehicle's answer: again when it is back
    }
    await this.report();
    this.maybeUpload();  // a newer plan may have come meanwhile
  }

  async close() {
    this.closed = true;
    for (const t of this.timers) clearInterval(t);
    clearTimeout(this.reopen);
    await this.reporting;
    await this.link?.close();
  }
}
