// Uploads a mission with the MAVLink mission protocol as PX4 and ArduPilot implement it
// (https://mavlink.io/en/services/mission.html, "Upload a Mission to the Vehicle"):
//
//   bridge  MISSION_COUNT(n)  ->  vehicle
//           <-  MISSION_REQUEST_INT(seq)       (or the deprecated MISSION_REQUEST)
//           MISSION_ITEM_INT(seq)  ->          (again for a repeated request)
//           ... until the vehicle has every item ...
//           <-  MISSION_ACK(type)              ACCEPTED, or the error shown to the operator
//
// A request not answered within `timeoutMs` (a lost MISSION_REQUEST_INT, a lost item) makes
// the bridge send its last message again (MISSION_COUNT, or the last item), at most `retries`
// times in a row; then the upload fails with "no answer". An ACK with an error ends it with
// that error (MAV_MISSION_<NAME>). Nothing but these messages is sent: no command, no mode.
import { common } from './mavlink_io.mjs';

export const UPLOAD_DEFAULTS = { timeoutMs: 1500, retries: 5 };

const RESULT_NAMES = common.MavMissionResult;

/// The MISSION_ITEM_INT of one item {lat, lon, alt, frame?}: a NAV_WAYPOINT, altitude in
/// metres in `frame` (default GLOBAL_RELATIVE_ALT_INT: above home), no hold, the autopilot's
/// acceptance radius, yaw left to the autopilot (NaN), autocontinue.
export function waypointItem(target, seq, item) {
  const m = new common.MissionItemInt();
  m.targetSystem = target.sysid;
  m.targetComponent = target.compid;
  m.seq = seq;
  m.frame = item.frame ?? common.MavFrame.GLOBAL_RELATIVE_ALT_INT;
  m.command = common.MavCmd.NAV_WAYPOINT;
  m.current = 0;
  m.autocontinue = 1;
  m.param1 = 0;
  m.param2 = 0;
  m.param3 = 0;
  m.param4 = NaN;
  m.x = Math.round(item.lat * 1e7);
  m.y = Math.round(item.lon * 1e7);
  m.z = item.alt;
  m.missionType = common.MavMissionType.MISSION;
  return m;
}

/// Resolves {ok: true, items, resent} once the vehicle accepted every item, or {ok: false,
/// error, items, resent}; never rejects. `target`: {sysid, compid} of the autopilot; `self`:
/// this end's sysid (requests for another ground station are not ours).
export function uploadMission(link, target, self, items, opts = {}) {
  const { timeoutMs, retries } = { ...UPLOAD_DEFAULTS, ...opts };
  const n = items.length;
  return new Promise((resolve) => {
    let last = null;      // the message to send again on a timeout
    let lastWhat = '';
    let tries = 0;
    let resent = 0;
    let timer = null;
    const requested = new Set();
    const finish = (result) => {
      clearTimeout(timer);
      link.off('message', onMessage);
      resolve({ ...result, items: n, resent });
    };
    const sendTimed = (msg, what) => {
      last = msg;
      lastWhat = what;
      link.send(msg);
      clearTimeout(timer);
      timer = setTimeout(onTimeout, timeoutMs);
    };
    const onTimeout = () => {
      if (tries >= retries) return finish({ ok: false, error: `no answer from the vehicle to ${lastWhat} after ${retries + 1} tries` });
      ++tries;
      ++resent;
      sendTimed(last, lastWhat);
    };
    const ours = (m) => m.sysid === target.sysid && (m.data.targetSystem === self || m.data.targetSystem === 0) &&
      (m.data.missionType ?? 0) === common.MavMissionType.MISSION;
    const onMessage = (m) => {
      if (!ours(m)) return;
      if (m.name === 'MISSION_REQUEST_INT' || m.name === 'MISSION_REQUEST') {
        const seq = m.data.seq;
        if (seq < 0 || seq >= n) return;
        tries = 0;
        requested.add(seq);
        sendTimed(waypointItem(target, seq, items[seq]), `MISSION_ITEM_INT ${seq}`);
      } else if (m.name === 'MISSION_ACK') {
        const type = m.data.type;
        if (type === RESULT_NAMES.ACCEPTED && requested.size === n) return finish({ ok: true });
        if (type === RESULT_NAMES.ACCEPTED) return finish({ ok: false, error: `the vehicle acknowledged after ${requested.size} of ${n} items` });
        finish({ ok: false, error: `MAV_MISSION_${RESULT_NAMES[type] ?? type}` });
      }
    };
    link.on('message', onMessage);
    const count = new common.MissionCount();
    count.targetSystem = target.sysid;
    count.targetComponent = target.compid;
    count.count = n;
    count.missionType = common.MavMissionType.MISSION;
    sendTimed(count, `MISSION_COUNT ${n}`);
  });
}
