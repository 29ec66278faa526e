#!/usr/bin/env bash
# `make fuzz`: builds the libFuzzer targets of tests/fuzz with clang (ASan+UBSan, libFuzzer's
# coverage) in build-fuzz/ and runs each in turn for FUZZ_SECONDS (default 600). The committed
# corpus (tests/fuzz/corpus/NAME) is read as seed only; new inputs go to a scratch folder
# (build-fuzz/fuzz-out/NAME/new), crashes, hangs and sanitizer reports to
# build-fuzz/fuzz-out/NAME/artifacts. Fails when any target found one. Prints per target the
# executions run and the final coverage (cov: edges, ft: features).
#
#   FUZZ_SECONDS=60 make fuzz                 a shorter run
#   FUZZ_TARGETS="scan bundle" make fuzz      some targets only
#   FUZZ_MERGE=1 make fuzz                    also minimise corpus + new inputs (-merge=1) into
#                                             a fresh folder that replaces the committed corpus
#                                             (files named regress-* are kept as they are)
#   FUZZ_BUILD=DIR, JOBS=N                    build folder, build jobs
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${FUZZ_BUILD:-build-fuzz}"
seconds="${FUZZ_SECONDS:-600}"
targets="${FUZZ_TARGETS:-mission_request scan bundle ws_command http_path http_front}"
jobs="${JOBS:-$(nproc)}"
merge="${FUZZ_MERGE:-0}"

# Assertions stay on (no -DNDEBUG): an engine or Eigen assertion is a finding too. -g1: line
# tables for the reports.
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1" -DUNISAT_FUZZ=ON -DUNISAT_WEB=OFF -DBUILD_TESTING=ON >/dev/null
build_targets=()
for t in $targets; do build_targets+=("fuzz_$t"); done
cmake --build "$build" -j "$jobs" --target "${build_targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# Files and bytes of a folder: "N files, B bytes".
size_of() {
  local n b
  n=$(find "$1" -type f | wc -l)
  b=$(find "$1" -type f -printf '%s\n' | awk '{s += $1} END {print s + 0}')
  echo "$n files, $b bytes"
}

failed=()
summary=()
for t in $targets; do
  exe="$build/tests/fuzz/fuzz_$t"
  corpus="tests/fuzz/corpus/$t"
  out="$build/fuzz-out/$t"
  rm -rf "$out"
  mkdir -p "$out/new" "$out/artifacts" "$corpus"
  echo "fuzz: $t for ${seconds} s (seed corpus: $(size_of "$corpus"))"
  start=$(date +%s)
  status=0
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -dict="tests/fuzz/dict/$t.dict" \
    -artifact_prefix="$out/artifacts/" -print_final_stats=1 "$out/new" "$corpus" >"$out/log" 2>&1 || status=$?
  wall=$(( $(date +%s) - start ))
  final=$(grep -E '^#[0-9]+.*(DONE|cov:)' "$out/log" | tail -n 1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/log" | tail -n 1)
  artifacts=$(find "$out/artifacts" -type f | wc -l)
  line="$t: ${execs:-?} executions in ${wall} s; final: ${final:-?}; new inputs: $(size_of "$out/new")"
  if [ "$status" -ne 0 ] || [ "$artifacts" -ne 0 ]; then
    failed+=("$t")
    line="$line; FAILED (exit $status, $artifacts artifacts in $out/artifacts, log $out/log)"
    grep -E '^(==[0-9]+==|SUMMARY|.*runtime error|fuzz_[a-z_]+: )' "$out/log" | head -n 20 >&2 || true
  elif [ "$merge" = 1 ]; then
    fresh="$out/merged"
    mkdir -p "$fresh"
    before="$(size_of "$corpus")"
    # -use_counters=0: the fewest inputs that keep every edge (hit-count buckets are found again
    # within seconds of a run), so that the committed corpus stays small.
    "$exe" -merge=1 -use_counters=0 -timeout=10 -rss_limit_mb=2048 "$fresh" "$corpus" "$out/new" \
      >"$out/merge.log" 2>&1
    # Inputs that once failed (regress-*) stay whatever their coverage.
    find "$corpus" -maxdepth 1 -type f -name 'regress-*' -exec cp {} "$fresh/" \;
    rm -rf "$corpus"
    mv "$fresh" "$corpus"
    line="$line; corpus merged: $before before, $(size_of "$corpus") after"
  fi
  echo "fuzz: $line"
  summary+=("$line")
done

echo
echo "fuzz summary (${seconds} s per target):"
for s in "${summary[@]}"; do echo "  $s"; done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (reproduce: $build/tests/fuzz/fuzz_NAME ARTIFACT)" >&2
  exit 1
fi
