#!/usr/bin/env bash
# Benchmark: GET /api/v1/missions/{id}/tracks under wrk (Debian's package) at 64 concurrent
# connections on loopback, while the demo mission runs at 10 ticks per second. Prints wrk's
# latency distribution and writes a JSON summary.
#   scripts/bench_rest.sh BUILD_DIR OUT.json [SECONDS=20] [CONNECTIONS=64]
set -euo pipefail
build="$1"; out="$2"; secs="${3:-20}"; conns="${4:-64}"
work="$(mktemp -d)"
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
"$build/unisat" serve --port 0 --db "$work/bench.db" --demo --log-level warn >"$work/out" 2>"$work/log" &
pid=$!
for _ in $(seq 100); do grep -q "http://" "$work/out" && break; sleep 0.1; done
port="$(sed -n 's|.*http://127.0.0.1:\([0-9]*\)/ .*|\1|p' "$work/out" | head -1)"
[ -n "$port" ] || { echo "bench_rest: server did not start"; cat "$work/log"; exit 1; }
id="$(curl -s "http://127.0.0.1:$port/api/v1/missions" | sed -n 's|.*"id":"\(m-[0-9a-f]*\)".*|\1|p')"
sleep 1
url="http://127.0.0.1:$port/api/v1/missions/$id/tracks"
wrk -t2 -c"$conns" -d"${secs}s" --latency "$url" | tee "$work/wrk"
p50="$(awk '$1=="50%"{print $2}' "$work/wrk")"; p99="$(awk '$1=="99%"{print $2}' "$work/wrk")"
rps="$(awk '/Requests\/sec/{print $2}' "$work/wrk")"
non2xx="$(awk '/Non-2xx/{print $NF}' "$work/wrk")"
ticks="$(curl -s "http://127.0.0.1:$port/api/v1/missions/$id" | sed -n 's|.*"ticks":\([0-9]*\).*|\1|p')"
cat >"$out" <<JSON
{"benchmark": "rest_tracks", "connections": $conns, "seconds": $secs, "threads": 2,
 "latency_p50": "$p50", "latency_p99": "$p99", "requests_per_s": $rps, "non_2xx": ${non2xx:-0},
 "mission_ticks_at_end": ${ticks:-0}}
JSON
echo "rest: GET tracks at $conns connections: p50 $p50, p99 $p99, $rps requests/s, non-2xx ${non2xx:-0}"
