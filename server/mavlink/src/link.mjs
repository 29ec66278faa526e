// A MAVLink link as QGroundControl and mavlink-router offer them, by URL:
//   udpin://HOST:PORT     listen for datagrams on HOST:PORT; answer every peer heard from
//                         (what a vehicle or mavlink-router sends to: QGC's default 14550)
//   udpout://HOST:PORT    send to HOST:PORT from an ephemeral port and read its answers
//                         (a router's UDP server endpoint, a vehicle that listens)
//   tcpout://HOST:PORT    connect to a TCP server (mavlink-router's 5760, ArduPilot SITL's
//                         5760), reconnected every second while it is down; tcp:// is the same
//   tcpin://HOST:PORT     accept TCP clients on HOST:PORT; send to every client
//   serial:///dev/PATH:BAUD  a serial port (set raw at BAUD with stty), where the OS has one
// A listening link on port 0 takes a free port (tests): `bound` then says which.
// Bytes are framed by node-mavlink (mavlink_io.mjs). Events: 'message' ({name, data, sysid,
// compid}), 'error' (a text for the operator; the link keeps trying).
import { spawnSync } from 'node:child_process';
import dgram from 'node:dgram';
import { EventEmitter } from 'node:events';
import { createReadStream, createWriteStream } from 'node:fs';
import net from 'node:net';
import { decoder, encoder } from './mavlink_io.mjs';

const SERIAL_BAUDS = [9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1500000];

/// {scheme, host, port} or {scheme: 'serial', path, baud}; throws an Error naming what is
/// wrong. The same grammar as the server's (api/wire/autopilot_json.cpp).
export function parseLinkUrl(url) {
  if (typeof url !== 'string') throw new Error('a link is a URL string');
  const serial = /^serial:\/\/(\/dev\/[A-Za-z0-9._\/-]+):(\d+)$/.exec(url);
  if (serial) {
    const baud = Number(serial[2]);
    if (!SERIAL_BAUDS.includes(baud)) throw new Error(`${url}: baud ${baud} is not one of ${SERIAL_BAUDS.join(', ')}`);
    return { scheme: 'serial', path: serial[1], baud };
  }
  const m = /^(udpin|udpout|tcpin|tcpout|tcp):\/\/(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.-]+):(\d{1,5})$/.exec(url);
  if (!m) throw new Error(`${url}: a link is udpin://HOST:PORT, udpout://HOST:PORT, tcpout://HOST:PORT, tcpin://HOST:PORT or serial:///dev/NAME:BAUD`);
  const port = Number(m[3]);
  const listens = m[1] === 'udpin' || m[1] === 'tcpin';
  if (port > 65535 || (port < 1 && !listens)) throw new Error(`${url}: port ${port} is not in ${listens ? 0 : 1}..65535`);
  return { scheme: m[1] === 'tcp' ? 'tcpout' : m[1], host: m[2].replace(/^\[|\]$/g, ''), port };
}

export class Link extends EventEmitter {
  /// opts: {sysid, compid} of this end (the bridge: 246/190 by default).
  constructor(url, opts = {}) {
    super();
    this.url = url;
    this.where = parseLinkUrl(url);
    this.encode = encoder(opts.sysid ?? 246, opts.compid ?? 190);
    this.decode = decoder((m) => this.emit('message', m));
    this.closed = false;
    this.peers = new Map();   // udpin: "addr:port" -> {address, port}
    this.clients = new Set(); // tcpin clients; tcpout: the one socket
    this.ready = this.open();
  }

  /// Resolves once the link can send (a bound socket, a listening server, an open port);
  /// tcpout resolves at once and connects in the background.
  async open() {
    const w = this.where;
    if (w.scheme === 'udpin' || w.scheme === 'udpout') {
      this.udp = dgram.createSocket(net.isIPv6(w.host) ? 'udp6' : 'udp4');
      this.udp.on('message', (bytes, rinfo) => {
        if (w.scheme === 'udpin') this.peers.set(`${rinfo.address}:${rinfo.port}`, { address: rinfo.address, port: rinfo.port });
        this.decode.write(bytes);
      });
      this.udp.on('error', (e) => this.emit('error', `${this.url}: ${e.message}`));
      await new Promise((resolve, reject) => {
        this.udp.once('error', reject);
        if (w.scheme === 'udpin') this.udp.bind(w.port, w.host, resolve);
        else this.udp.bind(0, resolve);
      });
      if (w.scheme === 'udpout') this.peers.set('out', { address: w.host, port: w.port });
      else this.bound = `udpin://${w.host.includes(':') ? `[${w.host}]` : w.host}:${this.udp.address().port}`;
    } else if (w.scheme === 'tcpin') {
      this.server = net.createServer((s) => this.adopt(s));
      await new Promise((resolve, reject) => {
        this.server.once('error', reject);
        this.server.listen(w.port, w.host, resolve);
      });
      this.server.on('error', (e) => this.emit('error', `${this.url}: ${e.message}`));
      this.bound = `tcpin://${w.host.includes(':') ? `[${w.host}]` : w.host}:${this.server.address().port}`;
    } else if (w.scheme === 'tcpout') {
      this.connect();
    } else {
      const stty = spawnSync('stty', ['-F', w.path, String(w.baud), 'raw', '-echo'], { encoding: 'utf8' });
      if (stty.status !== 0) throw new Error(`${this.url}: stty: ${(stty.stderr || stty.error?.message || '').trim()}`);
      this.serialIn = createReadStream(w.path);
      this.serialOut = createWriteStream(w.path, { flags: 'r+' });
      this.serialIn.on('data', (b) => this.decode.write(b));
      for (const s of [this.serialIn, this.serialOut]) s.on('error', (e) => this.emit('error', `${this.url}: ${e.message}`));
    }
  }

  adopt(socket) {
    this.clients.add(socket);
    socket.on('data', (b) => this.decode.write(b));
    socket.on('error', () => {});
    socket.on('close', () => this.clients.delete(socket));
  }

  connect() {
    if (this.closed) return;
    const s = net.connect(this.where.port, this.where.host);
    s.on('connect', () => this.adopt(s));
    s.on('error', (e) => this.emit('error', `${this.url}: ${e.message}`));
    s.on('close', () => {
      this.clients.delete(s);
      if (!this.closed) this.retry = setTimeout(() => this.connect(), 1000);
    });
  }

  /// Sends one message (a node-mavlink MavLinkData) to every peer; dropped when there is none
  /// yet (a udpin link before the vehicle spoke, a TCP link down), as on a radio.
  send(msg) {
    if (this.closed) return;
    const frame = this.encode(msg);
    if (this.udp) for (const p of this.peers.values()) this.udp.send(frame, p.port, p.address);
    for (const c of this.clients) if (!c.destroyed) c.write(frame);
    if (this.serialOut) this.serialOut.write(frame);
  }

  async close() {
    this.closed = true;
    clearTimeout(this.retry);
    await this.ready.catch(() => {});
    for (const c of this.clients) c.destroy();
    if (this.udp) await new Promise((r) => this.udp.close(r));
    if (this.server) await new Promise((r) => this.server.close(r));
    this.serialIn?.destroy();
    this.serialOut?.destroy();
    this.decode.end();
  }
}
