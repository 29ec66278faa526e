#!/usr/bin/env bash
# The soak of an operations team (issue 35): MISSIONS simulated missions at 10 ticks a second,
# VIEWERS WebSocket viewers and wrk on the REST API for SECONDS against one `unisat serve`, its
# RSS every 10 s; then SIGKILL with every mission running, the restart timed (fork to /healthz),
# every mission resumed for RESUME_SECONDS, and every mission's stored ticks checked (0..n-1,
# no gap, no orphan particle row). Prints one summary line and writes OUT (JSON, with every
# sample). The program is tests/bench/bench_soak.cpp; this builds it and runs it.
#
#   scripts/soak.sh [MISSIONS=20] [VIEWERS=100] [SECONDS=600] [OUT=build/bench/soak.json] [RESUME_SECONDS=20]
#
# BUILD=build-dir (default build). Needs wrk (scripts/setup.sh installs it). The issue's scale
# (20 missions, 100 viewers, 15 minutes) wants a machine of its own: the server and wrk each
# take a core.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
MISSIONS=${1:-20}
VIEWERS=${2:-100}
SECONDS_=${3:-600}
OUT=${4:-$BUILD/bench/soak.json}
RESUME=${5:-20}
for n in "$MISSIONS" "$VIEWERS" "$SECONDS_" "$RESUME"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "soak.sh: '$n' is not a whole number" >&2; exit 2; }
done
command -v wrk > /dev/null || { echo "soak.sh: wrk is not installed (scripts/setup.sh installs it)" >&2; exit 2; }
[[ -f "$BUILD/CMakeCache.txt" ]] || cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD" -j "$(nproc)" --target unisat bench_soak
mkdir -p "$(dirname "$OUT")"
echo "soak.sh: $MISSIONS missions, $VIEWERS viewers, $SECONDS_ s, then SIGKILL, restart and $RESUME s of resume" \
     "on $(nproc) cores ($(uname -n)); report in $OUT" >&2
exec "$BUILD/bench_soak" "$MISSIONS" "$VIEWERS" "$SECONDS_" "$OUT" 16 "$RESUME"
