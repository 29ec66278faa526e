#!/usr/bin/env bash
# scripts/study_grid.py, the grid of issue 29's map (docs/study.md), on a tiny run: it writes
# the nine cells' scenarios (Base with the world's sigma and P_S changed), runs the real
# `unisat bench` over them, and prints one row per cell and planner, the heat map valid SVG;
# the cells' worlds are the ones named (their truths die at the cell's P_S, the filter is told
# it). ctest passes UNISAT_BINARY and UNISAT_SOURCE_DIR.
set -euo pipefail

bin="${UNISAT_BINARY:?UNISAT_BINARY: the unisat executable}"
src="${UNISAT_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
fail() { echo "FAIL: $*" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

python3 "$src/scripts/study_grid.py" --binary "$bin" --runs 2 --steps 60 --jobs 2 \
  --planners unisat,multiobjective --out "$tmp/grid.json" --svg "$tmp/grid.svg" > "$tmp/table.md" 2> "$tmp/err.txt" \
  || { cat "$tmp/err.txt" >&2; fail "study_grid.py failed"; }
rows=$(grep -c '^| [0-9]' "$tmp/table.md") || true
[ "$rows" = 18 ] || { cat "$tmp/table.md" >&2; fail "expected 18 rows (9 cells x 2 planners), got $rows"; }
python3 - "$tmp" <<'PY' || fail "the results or the heat map are not what the cells say"
import json, sys, xml.dom.minidom
tmp = sys.argv[1]
d = json.load(open(f"{tmp}/grid.json"))
cells = sorted({r["scenario"] for r in d["runs"]})
assert len(cells) == 9, cells
assert all(len([r for r in d["runs"] if r["scenario"] == c]) == 4 for c in cells)
# A cell whose objects last 0.99 a step loses some of them in 60 steps (20 runs of objects
# over the nine cells' three P_S rows would lose none only by chance); P_S 1 loses none.
died = {c: sum(r["truth"] for r in d["runs"] if r["scenario"] == c) for c in cells}
for s in ("0.1", "0.3", "1"):
    assert died[f"base-s{s}-ps1"] >= died[f"base-s{s}-ps0.99"], died
xml.dom.minidom.parse(f"{tmp}/grid.svg")
svg = open(f"{tmp}/grid.svg").read()
assert svg.count("<rect") >= 9 and "unisat - multiobjective" in svg
PY
# --from reads a results file without running the bench: the same table.
python3 "$src/scripts/study_grid.py" --from "$tmp/grid.json" > "$tmp/again.md"
cmp -s "$tmp/table.md" "$tmp/again.md" || fail "--from printed another table"
echo "PASS: study_grid.py: 9 cells x 2 planners, heat map, --from"
