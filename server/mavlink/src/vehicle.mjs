// What the bridge knows of one vehicle from what it sends: HEARTBEAT (which autopilot, its
// type, its flight mode, armed or not) and GLOBAL_POSITION_INT (position, altitudes,
// heading). The vehicle is the first system on the link whose HEARTBEAT comes from an
// autopilot (not a ground station, a router or an onboard computer), or the system id given.
import { minimal } from './mavlink_io.mjs';

const { MavAutopilot, MavType, MavModeFlag } = minimal;

/// Not vehicles: what else speaks on a shared link (QGroundControl, companions, gimbals...).
const NOT_VEHICLES = new Set([MavType.GCS, MavType.ONBOARD_CONTROLLER, MavType.GIMBAL, MavType.ADSB, MavType.CAMERA,
  MavType.ANTENNA_TRACKER, MavType.CHARGING_STATION, MavType.FLARM, MavType.SERVO, MavType.ODID, MavType.LOG,
  MavType.BATTERY, MavType.PARACHUTE, MavType.IMU, MavType.GPS, MavType.WINCH]);

const PX4_MAIN = { 1: 'Manual', 2: 'Altitude', 3: 'Position', 5: 'Acro', 6: 'Offboard', 7: 'Stabilized', 8: 'Rattitude' };
const PX4_AUTO = { 1: 'Ready', 2: 'Takeoff', 3: 'Hold', 4: 'Mission', 5: 'Return', 6: 'Land', 8: 'Follow Me', 9: 'Precision Land' };
const COPTER = { 0: 'Stabilize', 1: 'Acro', 2: 'AltHold', 3: 'Auto', 4: 'Guided', 5: 'Loiter', 6: 'RTL', 7: 'Circle', 9: 'Land',
  11: 'Drift', 13: 'Sport', 16: 'PosHold', 17: 'Brake', 18: 'Throw', 21: 'Smart RTL' };
const PLANE = { 0: 'Manual', 1: 'Circle', 2: 'Stabilize', 3: 'Training', 4: 'Acro', 5: 'FBWA', 6: 'FBWB', 7: 'Cruise', 8: 'Autotune',
  10: 'Auto', 11: 'RTL', 12: 'Loiter', 13: 'Takeoff', 15: 'Guided', 17: 'QStabilize', 18: 'QHover', 19: 'QLoiter', 20: 'QLand', 21: 'QRTL' };
const FIXED_WING = new Set([MavType.FIXED_WING, MavType.VTOL_TAILSITTER_DUOROTOR, MavType.VTOL_TAILSITTER_QUADROTOR, MavType.VTOL_TILTROTOR,
  MavType.VTOL_FIXEDROTOR, MavType.VTOL_TAILSITTER, MavType.VTOL_TILTWING]);

export function autopilotName(a) {
  return a === MavAutopilot.PX4 ? 'px4' : a === MavAutopilot.ARDUPILOTMEGA ? 'ardupilot' : `mav_autopilot ${a}`;
}

/// {mode, mission_mode}: the mode's name as QGroundControl shows it, and whether it is the
/// mode in which the vehicle flies its uploaded mission (PX4 Mission, ArduPilot Auto).
export function flightMode(hb) {
  const custom = hb.customMode >>> 0;
  if (!(hb.baseMode & MavModeFlag.CUSTOM_MODE_ENABLED)) return { mode: `base mode ${hb.baseMode}`, mission_mode: false };
  if (hb.autopilot === MavAutopilot.PX4) {
    const main = (custom >>> 16) & 0xff;
    const sub = (custom >>> 24) & 0xff;
    if (main === 4) return { mode: PX4_AUTO[sub] ?? `Auto ${sub}`, mission_mode: sub === 4 };
    return { mode: PX4_MAIN[main] ?? `PX4 mode ${main}`, mission_mode: false };
  }
  if (hb.autopilot === MavAutopilot.ARDUPILOTMEGA) {
    const table = FIXED_WING.has(hb.type) ? PLANE : COPTER;
    return { mode: table[custom] ?? `mode ${custom}`, mission_mode: custom === (FIXED_WING.has(hb.type) ? 10 : 3) };
  }
  return { mode: `custom mode ${custom}`, mission_mode: false };
}

export class Vehicle {
  /// sysid: the vehicle's system id, or null for the first autopilot heard.
  constructor(sysid = null) {
    this.sysid = sysid;
    this.compid = null;
    this.heartbeat = null;       // {autopilot, type, mode, mission_mode, armed, system_status}
    this.position = null;        // {lat, lon, alt_msl, alt_rel, heading, vx, vy}
    this.lastHeartbeatMs = null; // Date.now() of the last HEARTBEAT
  }

  /// Takes one message; returns 'heartbeat' or 'position' when it was the vehicle's.
  take(m, nowMs = Date.now()) {
    if (m.name === 'HEARTBEAT') {
      const hb = m.data;
      if (hb.autopilot === MavAutopilot.INVALID || NOT_VEHICLES.has(hb.type)) return null;
      if (this.sysid === null) this.sysid = m.sysid;
      if (m.sysid !== this.sysid) return null;
      if (this.compid === null) this.compid = m.compid;
      if (m.compid !== this.compid) return null;
      const { mode, mission_mode } = flightMode(hb);
      this.heartbeat = {
        autopilot: autopilotName(hb.autopilot), type: hb.type, mode, mission_mode,
        armed: (hb.baseMode & MavModeFlag.SAFETY_ARMED) !== 0, system_status: hb.systemStatus,
      };
      this.lastHeartbeatMs = nowMs;
      return 'heartbeat';
    }
    if (m.name === 'GLOBAL_POSITION_INT' && m.sysid === this.sysid && (this.compid === null || m.compid === this.compid)) {
      const p = m.data;
      this.position = {
        lat: p.lat / 1e7, lon: p.lon / 1e7, alt_msl: p.alt / 1000, alt_rel: p.relativeAlt / 1000,
        heading: p.hdg === 65535 ? null : p.hdg / 100, vx: p.vx / 100, vy: p.vy / 100,
      };
      return 'position';
    }
    return null;
  }

  /// The autopilot's ids for addressing it, once heard.
  target() { return this.sysid === null || this.compid === null ? null : { sysid: this.sysid, compid: this.compid }; }
}
