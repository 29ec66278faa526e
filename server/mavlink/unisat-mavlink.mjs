#!/usr/bin/env node
// unisat-mavlink: the MAVLink bridge beside `unisat serve` (docs/autopilot.md).
//
//   node server/mavlink/unisat-mavlink.mjs --server http://127.0.0.1:8080 [--token TOKEN]
//        [--mission ID] [--link-timeout S] [--sysid N] [--poll-ms MS]
//        [--upload-timeout-ms MS] [--upload-retries N]
//
// The token may also come from UNISAT_TOKEN (an operator's: the bridge posts poses and
// reports). Logs go to stderr; SIGINT or SIGTERM closes every link and exits.
import { Bridge } from './src/bridge.mjs';

const USAGE = 'usage: unisat-mavlink.mjs --server URL [--token TOKEN] [--mission ID] [--link-timeout S] [--sysid N] ' +
  '[--poll-ms MS] [--upload-timeout-ms MS] [--upload-retries N]';

function parse(argv) {
  const known = new Set(['--server', '--token', '--mission', '--link-timeout', '--sysid', '--poll-ms', '--upload-timeout-ms', '--upload-retries']);
  const o = {};
  for (let i = 0; i < argv.length; i += 2) {
    if (argv[i] === '--help') return null;
    if (!known.has(argv[i])) throw new Error(`unknown option ${argv[i]}`);
    if (i + 1 >= argv.length) throw new Error(`${argv[i]} needs a value`);
    o[argv[i]] = argv[i + 1];
  }
  if (!o['--server']) throw new Error('--server is required');
  const number = (flag, lo, hi, fallback) => {
    if (o[flag] === undefined) return fallback;
    const v = Number(o[flag]);
    if (!Number.isFinite(v) || v < lo || v > hi) throw new Error(`${flag} must be a number in ${lo}..${hi}, got '${o[flag]}'`);
    return v;
  };
  return {
    server: o['--server'],
    token: o['--token'] ?? process.env.UNISAT_TOKEN ?? null,
    mission: o['--mission'] ?? null,
    linkTimeoutMs: number('--link-timeout', 0.5, 60, 3) * 1000,
    sysid: Math.round(number('--sysid', 1, 255, 246)),
    pollMs: number('--poll-ms', 50, 10000, 250),
    upload: { timeoutMs: number('--upload-timeout-ms', 50, 60000, 1500), retries: Math.round(number('--upload-retries', 0, 100, 5)) },
  };
}

let opts;
try {
  opts = parse(process.argv.slice(2));
} catch (e) {
  console.error(`unisat-mavlink: ${e.message}\n${USAGE}`);
  process.exit(2);
}
if (!opts) {
  console.log(USAGE);
  process.exit(0);
}
const bridge = new Bridge({ ...opts, log: (text) => console.error(`unisat-mavlink: ${text}`) });
await bridge.start();
console.error(`unisat-mavlink: bridging ${opts.mission ?? 'every running live mission'} of ${opts.server}`);
for (const sig of ['SIGINT', 'SIGTERM']) {
  process.on(sig, async () => {
    await bridge.stop();
    process.exit(0);
  });
}
