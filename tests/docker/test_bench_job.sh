#!/usr/bin/env bash
# The Kubernetes bench study (docker/k8s/bench-job.yaml) without Kubernetes: takes the shard
# Job's container command and the merge Job's script from the manifest, runs the shards as
# separate `unisat` processes in parallel (as the Job's pods are), merges them with the merge
# Job's own shell script, and checks that the result is the one a single process gives.
# Smaller than the real study (--runs 12, not 100: 8 shards of 2 or 1 runs, uneven as 100/8
# is). ctest passes UNISAT_BINARY and UNISAT_SOURCE_DIR.
set -euo pipefail

bin="${UNISAT_BINARY:?UNISAT_BINARY: the unisat executable}"
src="${UNISAT_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
manifest="$src/docker/k8s/bench-job.yaml"
runs=12

fail() { echo "FAIL: $*" >&2; exit 1; }
python3 -c 'import yaml' 2>/dev/null || fail "python3 cannot import yaml (Debian: python3-yaml)"

tmp="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT

# The manifest, checked and turned into commands: one file per shard command (NUL-separated
# argv), the merge script, the single-process command.
python3 - "$manifest" "$bin" "$tmp" "$runs" <<'PY'
import re, sys, yaml

manifest, binary, tmp, runs = sys.argv[1:]
ENTRYPOINT = "/opt/unisat/bin/unisat"  # docker/Dockerfile's ENTRYPOINT
docs = [d for d in yaml.safe_load_all(open(manifest)) if d]
def fail(msg):
    sys.exit(f"FAIL: {manifest}: {msg}")

jobs = {d["metadata"]["name"]: d for d in docs if d.get("kind") == "Job"}
pvcs = {d["metadata"]["name"]: d for d in docs if d.get("kind") == "PersistentVolumeClaim"}
indexed = [j for j in jobs.values() if j["spec"].get("completionMode") == "Indexed"]
if len(indexed) != 1: fail("expected one Indexed Job, found %d" % len(indexed))
shard_job = indexed[0]
merge_job = jobs.get("bench-merge") or fail("no Job bench-merge")
n = shard_job["spec"]["completions"]
if shard_job["spec"].get("parallelism") != n: fail("parallelism differs from completions")

def container(job):
    pod = job["spec"]["template"]["spec"]
    if pod.get("restartPolicy") not in ("Never", "OnFailure"): fail("a Job's restartPolicy must be Never or OnFailure")
    (c,) = pod["containers"]
    mounts = {m["name"]: m["mountPath"] for m in c.get("volumeMounts", [])}
    claims = {v["name"]: v["persistentVolumeClaim"]["claimName"] for v in pod.get("volumes", [])
              if "persistentVolumeClaim" in v}
    results = [name for name, path in mounts.items() if path == "/results"]
    if len(results) != 1 or results[0] not in claims: fail(f"{job['metadata']['name']}: no volume claim at /results")
    claim = claims[results[0]]
    if claim not in pvcs: fail(f"claim {claim} is not in the file")
    if "ReadWriteMany" not in pvcs[claim]["spec"]["accessModes"]: fail(f"{claim} is not ReadWriteMany")
    return c

def expand(arg, env):
    # Kubernetes' $(VAR) expansion of command and args: $$ is a literal $, an unknown
    # variable stays as written.
    return re.sub(r"\$\$|\$\(([A-Za-z_][A-Za-z0-9_]*)\)",
                  lambda m: "$" if m.group(0) == "$$" else env.get(m.group(1), m.group(0)), arg)

def localise(arg):
    return arg.replace(ENTRYPOINT, binary).replace("/results", tmp + "/results")

c = container(shard_job)
argv = [ENTRYPOINT] if "command" not in c else list(c["command"])
argv += [str(a) for a in c.get("args", [])]
if argv[0] != ENTRYPOINT or argv[1] != "bench": fail(f"the shard command is not `unisat bench`: {argv}")
if "--runs" not in argv or "--shard" not in argv: fail("the shard command has no --runs or no --shard")
argv[argv.index("--runs") + 1] = runs
if argv[argv.index("--shard") + 1] != f"$(JOB_COMPLETION_INDEX)/{n}": fail(f"--shard is not $(JOB_COMPLETION_INDEX)/{n}")
for i in range(n):
    env = {"JOB_COMPLETION_INDEX": str(i)}  # the Job controller's, per pod
    with open(f"{tmp}/shard-{i}.argv", "w") as f:
        f.write("\0".join(localise(expand(a, env)) for a in argv) + "\0")

# The single process: the same study without --shard, its own output file.
single = list(argv)
k = single.index("--shard")
del single[k:k + 2]
single[single.index("--out") + 1] = f"{tmp}/single.json"
single += ["--svg", f"{tmp}/single.svg"]
with open(f"{tmp}/single.argv", "w") as f:
    f.write("\0".join(localise(a) for a in single) + "\0")

m = container(merge_job)
cmd = list(m.get("command", [])) + list(m.get("args", []))
if cmd[:2] != ["/bin/sh", "-c"] or len(cmd) != 3: fail(f"the merge is not one `/bin/sh -c` script: {cmd}")
script = cmd[2]
with open(f"{tmp}/merge.sh", "w") as f:
    f.write(localise(script))
with open(f"{tmp}/shards", "w") as f:
    f.write(f"{n}\n")
print(f"bench job: {n} shards of `{' '.join(argv[1:])}` (--runs {runs} here), merged by bench-merge")
PY

mkdir -p "$tmp/results"
n="$(cat "$tmp/shards")"

# The shards in parallel, each its own process, as the Job's pods.
for ((i = 0; i < n; i++)); do
  mapfile -d '' argv <"$tmp/shard-$i.argv"
  "${argv[@]}" >"$tmp/shard-$i.out" 2>"$tmp/shard-$i.err" </dev/null &
  pids+=("$!")
done
mapfile -d '' argv <"$tmp/single.argv"
"${argv[@]}" >"$tmp/single.out" 2>"$tmp/single.err" </dev/null &
single_pid=$!
pids+=("$single_pid")
for ((i = 0; i < n; i++)); do
  rc=0
  wait "${pids[$i]}" || rc=$?
  [ "$rc" -eq 0 ] || { cat "$tmp/shard-$i.err" >&2; fail "shard $i exited with $rc"; }
done
rc=0
wait "$single_pid" || rc=$?
[ "$rc" -eq 0 ] || { cat "$tmp/single.err" >&2; fail "the single run exited with $rc"; }
pids=()

# The merge Job's script refuses an incomplete set of shards.
last=$((n - 1))
mv "$tmp/results/shard-$last.json" "$tmp/shard-aside.json"
if sh -c "$(cat "$tmp/merge.sh")" >"$tmp/merge.out" 2>"$tmp/merge.err"; then
  fail "the merge script merged $((n - 1)) of $n shards"
fi
grep -q "expected the $n shards" "$tmp/merge.err" || { cat "$tmp/merge.err" >&2; fail "no message for a missing shard"; }
mv "$tmp/shard-aside.json" "$tmp/results/shard-$last.json"

# The merge, with the Job's own script (the shell expands shard-*.json).
sh -c "$(cat "$tmp/merge.sh")" >"$tmp/merge.out" 2>"$tmp/merge.err" || { cat "$tmp/merge.err" >&2; fail "the merge failed"; }

# The merged study is the single run's: the same aggregates and table, the same runs (in
# another order, and their wall-clock "seconds" differ), the same configuration (the merge
# drops each shard's "shard"), the same plot.
python3 - "$tmp" "$n" "$runs" <<'PY'
import json, sys
tmp, n, runs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def fail(msg):
    sys.exit("FAIL: " + msg)
single = json.load(open(f"{tmp}/single.json"))
merged = json.load(open(f"{tmp}/results/study.json"))
for i in range(n):
    s = json.load(open(f"{tmp}/results/shard-{i}.json"))
    if s["config"].get("shard") != f"{i}/{n}": fail(f"shard {i}: config.shard is {s['config'].get('shard')}")
    if sorted({r["run"] for r in s["runs"]}) != [r for r in range(runs) if r % n == i]: fail(f"shard {i}: wrong runs")
if "shard" in merged["config"]: fail("the merged config keeps a shard")
if merged["config"] != single["config"]: fail(f"config: {merged['config']} != {single['config']}")
if merged["results"] != single["results"]: fail("the merged aggregates differ from the single run's")
def runs_of(d):
    return sorted(({k: v for k, v in r.items() if k != "seconds"} for r in d["runs"]),
                  key=lambda r: (r["scenario"], r["planner"], r["run"]))
if runs_of(merged) != runs_of(single): fail("the merged runs differ from the single run's")
planners = len(single["config"]["planners"]) * len(single["config"]["scenarios"])
if len(single["results"]) != planners or any(a["runs"] != runs for a in single["results"]):
    fail(f"expected {planners} aggregates of {runs} runs")
print(f"bench job: {n} shards merged = one run ({len(merged['runs'])} runs, {planners} aggregates)")
PY
cmp -s "$tmp/merge.out" "$tmp/single.out" || { diff "$tmp/merge.out" "$tmp/single.out" >&2; fail "the printed tables differ"; }
cmp -s "$tmp/results/study.svg" "$tmp/single.svg" || fail "the merged plot differs from the single run's"
echo "PASS"
