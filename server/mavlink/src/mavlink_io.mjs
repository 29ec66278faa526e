// MAVLink framing through node-mavlink (its splitter, parser, message classes and CRC
// extras; nothing hand-framed): bytes in -> decoded messages, messages -> MAVLink 2 frames
// with this end's system and component id and its own sequence number.
import { PassThrough } from 'node:stream';
import mavlink from 'node-mavlink';

const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = mavlink;
export { minimal, common };

/// The messages this project reads, by id (the common dialect includes minimal's).
export const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

/// A byte sink that calls onMessage({name, data, sysid, compid}) per decoded frame (frames
/// with a bad CRC or an unknown id are dropped by the splitter or skipped here).
export function decoder(onMessage) {
  const input = new PassThrough();
  const packets = input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser());
  packets.on('data', (packet) => {
    const cls = REGISTRY[packet.header.msgid];
    if (!cls) return;
    let data;
    try {
      data = packet.protocol.data(packet.payload, cls);
    } catch {
      return;  // a payload node-mavlink cannot read: not ours to guess at
    }
    onMessage({ name: cls.MSG_NAME, data, sysid: packet.header.sysid, compid: packet.header.compid });
  });
  return { write: (bytes) => input.write(bytes), end: () => input.end() };
}

/// MAVLink 2 frames from (sysid, compid), numbered 0..255 in order.
export function encoder(sysid, compid) {
  const protocol = new MavLinkProtocolV2(sysid, compid);
  let seq = 0;
  return (msg) => {
    const frame = protocol.serialize(msg, seq);
    seq = (seq + 1) & 255;
    return frame;
  };
}
