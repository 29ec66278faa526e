#!/usr/bin/env bash
# Packaging without Docker (no engine runs in CI): installs the runtime layout from this build
# tree with scripts/build-release.sh --layout-only (the script the Dockerfile builds with; no
# rebuild), starts the installed server with the image's own CMD as the image's user and as
# PID 1 when the machine allows it, and checks docker/Dockerfile, docker/compose.yaml and
# docker/k8s/bench-job.yaml against the repository and each other. ctest passes
# UNISAT_BUILD_DIR (a built Release tree with the web app) and UNISAT_SOURCE_DIR.
set -euo pipefail

src="${UNISAT_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
build="${UNISAT_BUILD_DIR:?UNISAT_BUILD_DIR: a built tree (unisat and web_app)}"
image_uid=10001  # docker/Dockerfile's user `unisat` (checked below)

fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }
skip() { echo "SKIP: $*"; }

python3 -c 'import yaml' 2>/dev/null || fail "python3 cannot import yaml (Debian: python3-yaml)"

tmp="$(mktemp -d)"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then kill -KILL "$server_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
chmod 0755 "$tmp"  # the image's uid must reach the layout and the database folder

# ---- 1. The files, read and checked against each other (python: Dockerfile, YAML) ----------
# Writes: build.pkgs, runtime.pkgs, cmd.argv (the image's CMD, NUL-separated), health.cmd,
# and the build stage's COPY steps applied to ctx/ (the container's / is ctx/).
python3 - "$src" "$build" "$tmp" "$image_uid" <<'PY'
import glob, json, os, re, shlex, shutil, sys, yaml

src, build, tmp, image_uid = sys.argv[1:]
dockerfile = os.path.join(src, "docker", "Dockerfile")
def fail(msg):
    sys.exit("FAIL: " + msg)
def ok(msg):
    print("ok: " + msg)

# Dockerfile instructions: continuation lines joined, comment lines dropped.
instrs, cur = [], ""
for line in open(dockerfile):
    s = line.rstrip("\n")
    if s.lstrip().startswith("#"):  # comments (also inside a continued instruction)
        continue
    if s.endswith("\\"):
        cur += s[:-1] + " "
        continue
    cur += s
    if cur.strip():
        word, _, rest = cur.strip().partition(" ")
        instrs.append((word.upper(), rest.strip()))
    cur = ""
stages, stage = {}, None
for word, rest in instrs:
    if word == "FROM":
        m = re.fullmatch(r"(\S+)\s+AS\s+(\S+)", rest, re.I) or fail(f"Dockerfile: FROM without a stage name: {rest}")
        stage = m.group(2)
        stages[stage] = {"from": m.group(1), "steps": []}
    elif stage is None:
        fail(f"Dockerfile: {word} before FROM")
    else:
        stages[stage]["steps"].append((word, rest))
if list(stages) != ["build", "runtime"]: fail(f"Dockerfile: stages {list(stages)}, expected build, runtime")
if stages["build"]["from"] != "debian:12" or stages["runtime"]["from"] != "debian:12-slim":
    fail("Dockerfile: the stages must be FROM debian:12 and debian:12-slim")

def apt_packages(stage):
    pkgs = []
    for word, rest in stages[stage]["steps"]:
        if word != "RUN":
            continue
        for cmd in re.split(r"&&|;|\|\|?", rest):
            t = shlex.split(cmd)
            if "apt-get" in t and "install" in t:
                pkgs += [p for p in t[t.index("install") + 1:] if not p.startswith("-")]
    return pkgs
build_pkgs, runtime_pkgs = apt_packages("build"), apt_packages("runtime")
if not build_pkgs or not runtime_pkgs: fail("Dockerfile: a stage installs no apt packages")

# The build stage's packages are scripts/setup.sh's without the test-only ones, plus Node.js,
# npm and CA certificates (setup.sh installs node only where it is missing).
setup = open(os.path.join(src, "scripts", "setup.sh")).read()
m = re.search(r"^packages=\((.*?)\)", setup, re.S | re.M) or fail("scripts/setup.sh: no packages=(...)")
setup_pkgs = set(m.group(1).split())
test_only = {"catch2", "sqlite3", "wrk", "curl", "chromium", "python3", "python3-yaml", "gdal-bin",
             "clang", "libclang-rt-14-dev",  # `make fuzz`
             "ccache"}  # a developer's compiler cache: an image is built once
expected = (setup_pkgs - test_only) | {"nodejs", "npm", "ca-certificates"}
if set(build_pkgs) != expected:
    fail(f"Dockerfile build stage apt packages {sorted(build_pkgs)}; scripts/setup.sh without the test-only "
         f"{sorted(test_only)} gives {sorted(expected)}")
ok(f"build stage installs setup.sh's build packages: {' '.join(build_pkgs)}")

# Building happens only through scripts/build-release.sh: one RUN calls it with /opt/unisat,
# no RUN of either stage compiles or bundles by itself.
def commands(run):
    return [shlex.split(c) for c in re.split(r"&&|;|\|\|?", run) if c.strip()]
runs = [(st, rest) for st in stages for word, rest in stages[st]["steps"] if word == "RUN"]
calls = [r for st, r in runs if any(t[-2:] == ["scripts/build-release.sh", "/opt/unisat"] for t in commands(r))]
if len(calls) != 1 or not any(r in calls for st, r in runs if st == "build"):
    fail(f"Dockerfile: expected one RUN of scripts/build-release.sh /opt/unisat in the build stage, found {calls}")
tools = {"cmake", "make", "ninja", "cc", "c++", "gcc", "g++", "clang", "clang++", "node", "npx", "esbuild"}
for st, r in runs:
    for t in commands(r):
        if "apt-get" in t or t[-2:] == ["scripts/build-release.sh", "/opt/unisat"]:
            continue
        if any(os.path.basename(w) in tools or w.endswith("build.mjs") for w in t):
            fail(f"Dockerfile ({st}): RUN builds without scripts/build-release.sh: {' '.join(t)}")
ok("the image builds only through scripts/build-release.sh /opt/unisat")

# The build stage's COPY steps, applied to ctx/ as Docker would (from the repository root as
# the context): the script can then configure that tree (below), and every file the compiler
# and the web bundler read for this build tree must be in it.
ctx = os.path.join(tmp, "ctx")
workdir = "/"
for word, rest in stages["build"]["steps"]:
    if word == "WORKDIR":
        workdir = os.path.join(workdir, rest)
    if word != "COPY":
        continue
    args = shlex.split(rest)
    if any(a.startswith("--") for a in args): fail(f"Dockerfile build stage: COPY flags not emulated: {rest}")
    *srcs, dest = args
    dest_abs = os.path.join(workdir, dest)
    into_dir = dest.endswith("/") or len(srcs) > 1
    for s in srcs:
        paths = glob.glob(os.path.join(src, s)) or fail(f"Dockerfile: COPY {s}: no such file in the repository")
        for p in paths:
            target = ctx + (os.path.join(dest_abs, os.path.basename(p)) if into_dir and os.path.isfile(p) else dest_abs)
            if os.path.isdir(p):
                shutil.copytree(p, target, dirs_exist_ok=True)
            else:
                os.makedirs(os.path.dirname(target), exist_ok=True)
                shutil.copy2(p, target)
workdir_ctx = ctx + workdir
with open(os.path.join(tmp, "ctx.workdir"), "w") as f:
    f.write(workdir_ctx)
copied = lambda rel: os.path.exists(os.path.join(workdir_ctx, rel))
read = set()
real_src, real_build = os.path.realpath(src), os.path.realpath(build)
for d in glob.glob(os.path.join(build, "**", "*.o.d"), recursive=True):
    if os.path.relpath(d, build).split(os.sep)[0] == "tests":
        continue
    text = open(d).read().replace("\\\n", " ")
    # A relative path is relative to the compile's working directory, the folder above
    # CMakeFiles/ (ccache's base_dir makes the paths under the clone relative).
    cwd = d[:d.rindex(os.sep + "CMakeFiles" + os.sep)] if (os.sep + "CMakeFiles" + os.sep) in d else os.path.dirname(d)
    for dep in text.split(":", 1)[1].split():
        if dep.startswith("/usr/"):  # system headers: the build stage's packages
            continue
        dep = os.path.realpath(os.path.join(cwd, dep))
        if not os.path.exists(dep):  # a stale dependency file of a source moved since
            continue
        if dep.startswith(real_src + os.sep) and not dep.startswith(real_build + os.sep):
            read.add(os.path.relpath(dep, real_src))
if not read: fail(f"{build}: no compiler dependency files (*.o.d) of a built tree")
for m in glob.glob(os.path.join(build, "web", "*.map")):
    for s in json.load(open(m))["sources"]:
        p = os.path.realpath(os.path.join(build, "web", s))
        rel = os.path.relpath(p, os.path.realpath(src))
        if not rel.startswith("web/node_modules/"):  # npm ci in the image installs those
            read.add(rel)
missing = sorted(r for r in read if not copied(r))
if missing: fail(f"Dockerfile: the build reads files its COPY steps leave out: {missing[:20]}")
ok(f"the build stage's COPY steps hold the {len(read)} source files the build reads")

# The runtime stage: the layout from the build stage, a non-root user, the volume, the port,
# the health check on /healthz, the ENTRYPOINT and the CMD of the server.
rt = stages["runtime"]["steps"]
def one(word):
    v = [r for w, r in rt if w == word]
    if len(v) != 1: fail(f"Dockerfile runtime stage: expected one {word}, found {len(v)}")
    return v[0]
if not any(w == "COPY" and re.fullmatch(r"--from=build\s+/opt/unisat\s+/opt/unisat/?", r) for w, r in rt):
    fail("Dockerfile runtime stage: no COPY --from=build /opt/unisat /opt/unisat")
user = one("USER").split(":")[0]
useradd = [r for w, r in rt if w == "RUN" and "useradd" in r]
if user != "unisat" or not useradd or not re.search(rf"useradd\b.*--uid\s+{image_uid}\b.*\bunisat\b", useradd[0]):
    fail(f"Dockerfile: the runtime user must be unisat with uid {image_uid}")
if json.loads(one("VOLUME")) != ["/var/lib/unisat"]: fail("Dockerfile: VOLUME must be /var/lib/unisat")
if one("EXPOSE") != "8080": fail("Dockerfile: EXPOSE must be 8080")
entry = json.loads(one("ENTRYPOINT"))
if entry != ["/opt/unisat/bin/unisat"]: fail(f"Dockerfile: ENTRYPOINT {entry}")
cmd = json.loads(one("CMD"))
want = ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/var/lib/unisat/unisat.db",
        "--tokens", "/run/secrets/unisat-tokens.json"]
if cmd != want: fail(f"Dockerfile: CMD {cmd}, expected {want}")
hc = one("HEALTHCHECK")
m = re.search(r"\bCMD\s+(.*)$", hc) or fail("Dockerfile: HEALTHCHECK without CMD")
health = m.group(1)
if "http://127.0.0.1:8080/healthz" not in health: fail(f"Dockerfile: HEALTHCHECK does not ask /healthz: {health}")
with open(os.path.join(tmp, "health.cmd"), "w") as f:
    f.write(health)
with open(os.path.join(tmp, "cmd.argv"), "w") as f:
    f.write("\0".join(entry + cmd) + "\0")
with open(os.path.join(tmp, "build.pkgs"), "w") as f:
    f.write("\n".join(build_pkgs) + "\n")
with open(os.path.join(tmp, "runtime.pkgs"), "w") as f:
    f.write("\n".join(runtime_pkgs) + "\n")
ok(f"runtime stage: user unisat ({image_uid}), VOLUME, EXPOSE 8080, HEALTHCHECK, ENTRYPOINT and CMD")

# compose.yaml: valid YAML, the same image contract (tokens secret where the CMD reads it,
# the database volume, the port on loopback only, the same health check, a restart policy).
compose = yaml.safe_load(open(os.path.join(src, "docker", "compose.yaml")))
(svc,) = compose["services"].values()
if svc["build"]["dockerfile"] != "docker/Dockerfile" or svc["build"]["context"] != "..":
    fail("compose.yaml: build is not ../ with docker/Dockerfile")
if svc["ports"] != ["127.0.0.1:8080:8080"]: fail(f"compose.yaml: ports {svc['ports']}")
if not any(v.split(":")[1] == "/var/lib/unisat" and v.split(":")[0] in (compose.get("volumes") or {})
           for v in svc["volumes"]):
    fail("compose.yaml: no named volume at /var/lib/unisat")
(sec,) = svc["secrets"]
target = sec["target"] if sec["target"].startswith("/") else "/run/secrets/" + sec["target"]
if target != cmd[cmd.index("--tokens") + 1] or sec["source"] not in compose["secrets"]:
    fail(f"compose.yaml: the tokens secret is mounted at {target}, the CMD reads {cmd[cmd.index('--tokens') + 1]}")
if "http://127.0.0.1:8080/healthz" not in svc["healthcheck"]["test"]: fail("compose.yaml: healthcheck is not /healthz")
if svc.get("restart") not in ("always", "unless-stopped", "on-failure"): fail("compose.yaml: no restart policy")
ok("compose.yaml: valid, secret at the CMD's --tokens, volume, 127.0.0.1:8080, healthcheck, restart")

# bench-job.yaml: valid YAML with the PVC and the two Jobs (tests/docker/test_bench_job.sh runs them).
kinds = sorted((d["kind"], d["metadata"]["name"])
               for d in yaml.safe_load_all(open(os.path.join(src, "docker", "k8s", "bench-job.yaml"))) if d)
if kinds != [("Job", "bench"), ("Job", "bench-merge"), ("PersistentVolumeClaim", "unisat-bench-results")]:
    fail(f"bench-job.yaml: {kinds}")
ok("docker/k8s/bench-job.yaml: valid, the PVC and the Jobs bench and bench-merge")
PY

# ---- 2. The Dockerfile's copied tree configures with the script (as the image's RUN would) --
ctx_src="$(cat "$tmp/ctx.workdir")"
BUILD_DIR="$tmp/ctx-build" bash "$ctx_src/scripts/build-release.sh" --configure-only >"$tmp/ctx-configure.log" 2>&1 ||
  { cat "$tmp/ctx-configure.log" >&2; fail "the Dockerfile's copied tree does not configure"; }
ok "the build stage's copied tree configures with scripts/build-release.sh --configure-only"

# ---- 3. The apt packages exist in Debian 12 -----------------------------------------------
codename="$(sed -n 's/^VERSION_CODENAME=//p' /etc/os-release 2>/dev/null || true)"
if [ "$codename" = bookworm ] && command -v apt-cache >/dev/null; then
  # One apt-cache call (each reads the package lists): a package it does not know prints no record.
  mapfile -t wanted < <(sort -u "$tmp/build.pkgs" "$tmp/runtime.pkgs")
  apt-cache show --no-all-versions "${wanted[@]}" 2>/dev/null | sed -n 's/^Package: //p' | sort -u >"$tmp/known.pkgs" || true
  unknown="$(comm -23 <(printf '%s\n' "${wanted[@]}") "$tmp/known.pkgs" | tr '\n' ' ')"
  [ -z "$unknown" ] || fail "Dockerfile: apt packages not in this machine's Debian 12 lists (apt-get update?): $unknown"
  ok "every apt package of the Dockerfile is in Debian 12: $(tr '\n' ' ' <"$tmp/runtime.pkgs")"
else
  skip "apt package check: this machine is not Debian 12 (bookworm)"
fi

# ---- 4. The runtime layout from this build tree (no rebuild) --------------------------------
prefix="$tmp/opt/unisat"
bash "$src/scripts/build-release.sh" --layout-only "$build" "$prefix" >"$tmp/layout.log" 2>&1 ||
  { cat "$tmp/layout.log" >&2; fail "build-release.sh --layout-only failed"; }
[ -x "$prefix/bin/unisat" ] || fail "no $prefix/bin/unisat"
grep -q '<main id="app">' "$prefix/bin/web/index.html" || fail "no browser app in $prefix/bin/web"
for f in "$src"/data/scenarios/*.json; do
  cmp -s "$f" "$prefix/share/unisat/scenarios/$(basename "$f")" || fail "scenario $(basename "$f") not installed"
done
"$prefix/bin/unisat" --help >/dev/null || fail "$prefix/bin/unisat --help exits with $?"
a="$("$prefix/bin/unisat" simulate --scenario base --planner unisat --seed 1 --steps 3 2>/dev/null)"
b="$("$prefix/bin/unisat" simulate --scenario "$prefix/share/unisat/scenarios/base.json" --planner unisat --seed 1 --steps 3 2>/dev/null)"
[ -n "$a" ] && [ "$a" = "$b" ] || fail "the installed base.json does not simulate as the built-in base"
ok "layout: bin/unisat, bin/web (the app), share/unisat/scenarios (the built-in ones)"

# Every shared library of the binary comes from a package the runtime stage installs.
if command -v dpkg >/dev/null && command -v ldd >/dev/null; then
  # Each library by the path ldd gives, its target and its other half of the merged /usr
  # (dpkg knows the path the package ships); one dpkg -S call for all of them.
  mapfile -t libs < <(ldd "$prefix/bin/unisat" | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}')
  [ "${#libs[@]}" -gt 0 ] || fail "ldd lists no library of $prefix/bin/unisat"
  paths=()
  for lib in "${libs[@]}"; do
    paths+=("$lib" "$(readlink -f "$lib")" "${lib/#\/usr\/lib\//\/lib\/}" "${lib/#\/lib\//\/usr\/lib\/}")
  done
  declare -A owner=()
  while IFS= read -r line; do
    owner["${line#*: }"]="${line%%: *}"
  done < <(dpkg -S "${paths[@]}" 2>/dev/null || true)
  for lib in "${libs[@]}"; do
    pkg=""
    for p in "$lib" "$(readlink -f "$lib")" "${lib/#\/usr\/lib\//\/lib\/}" "${lib/#\/lib\//\/usr\/lib\/}"; do
      [ -n "${owner[$p]:-}" ] && { pkg="${owner[$p]%%:*}"; break; }
    done
    [ -n "$pkg" ] || fail "ldd: no Debian package holds $lib"
    grep -qx "$pkg" "$tmp/runtime.pkgs" || fail "the binary needs $lib ($pkg), which the runtime stage does not install"
  done
  ok "every library of ldd unisat is in the runtime stage's packages"
else
  skip "library check: no dpkg or ldd"
fi

# ---- 5. The installed server, started with the image's CMD ----------------------------------
# Only the port (0: a free one), the database and the tokens file are this test's; the host
# stays 0.0.0.0, which needs the tokens. As root, it runs as the image's uid (setpriv) and,
# where PID namespaces are allowed, as PID 1 of its own namespace, as in a container (where
# SIGTERM from `docker stop` must still stop it cleanly).
mkdir -p "$tmp/var" "$tmp/secrets"
token="packaging-test-token-0123456789"
printf '{"tokens": [{"name": "ci", "token": "%s", "role": "admin"}]}\n' "$token" >"$tmp/secrets/tokens.json"
chmod 0600 "$tmp/secrets/tokens.json"
mapfile -d '' argv <"$tmp/cmd.argv"
argv[0]="$prefix/bin/unisat"
for ((i = 1; i < ${#argv[@]} - 1; i++)); do
  case "${argv[$i]}" in
    --port) argv[i + 1]=0 ;;
    --db) argv[i + 1]="$tmp/var/unisat.db" ;;
    --tokens) argv[i + 1]="$tmp/secrets/tokens.json" ;;
  esac
done

# Without the tokens, 0.0.0.0 is refused (hence the image's --tokens).
no_tokens=()
for ((i = 0; i < ${#argv[@]}; i++)); do
  if [ "${argv[$i]}" = --tokens ]; then i=$((i + 1)); else no_tokens+=("${argv[$i]}"); fi
done
rc=0
"${no_tokens[@]}" >/dev/null 2>"$tmp/no-tokens.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "give --tokens" "$tmp/no-tokens.err" || fail "--host 0.0.0.0 without --tokens: exit $rc"
ok "--host 0.0.0.0 without --tokens is refused (exit 2)"

wrap=()
as=""
pid1=no
if [ "$(id -u)" -eq 0 ]; then
  if command -v setpriv >/dev/null; then
    chown -R "$image_uid:$image_uid" "$tmp/var" "$tmp/secrets"
    wrap=(setpriv --reuid "$image_uid" --regid "$image_uid" --clear-groups --)
    as="uid $image_uid"
  else
    skip "running as the image's uid: no setpriv"
  fi
  if command -v unshare >/dev/null && unshare --pid --fork --kill-child true 2>/dev/null; then
    wrap=(unshare --pid --fork --kill-child "${wrap[@]}")
    pid1=yes
  else
    skip "running as PID 1: unshare --pid is not allowed here"
  fi
fi
"${wrap[@]}" "${argv[@]}" >"$tmp/serve.out" 2>"$tmp/serve.err" </dev/null &
outer=$!
server_pid=$outer
port=""
for _ in $(seq 100); do
  port="$(sed -n 's|^UniSaT Mission Server: http://[^ ]*:\([0-9]*\)/ .*|\1|p' "$tmp/serve.out")"
  [ -n "$port" ] && break
  kill -0 "$outer" 2>/dev/null || { cat "$tmp/serve.err" >&2; fail "the server exited at start"; }
  sleep 0.1
done
[ -n "$port" ] || { cat "$tmp/serve.err" >&2; fail "the server printed no URL in 10 s"; }
# The process to signal: the server itself (unshare's child is PID 1 of the namespace).
pid="$outer"
if [ "$pid1" = yes ]; then
  pid="$(ps -o pid= --ppid "$outer" | tr -d ' ')"
  [ -n "$pid" ] || fail "no server process under unshare"
fi
if [ -n "$as" ]; then
  [ "$(ps -o uid= -p "$pid" | tr -d ' ')" = "$image_uid" ] || fail "the server does not run as $as"
  [ -f "$tmp/var/unisat.db" ] && [ "$(stat -c %u "$tmp/var/unisat.db")" = "$image_uid" ] || fail "database not created by $as"
fi
base="http://127.0.0.1:$port"
curl -fsS -m 5 "$base/" | grep -q '<main id="app">' || fail "GET / does not serve the browser app"
[ "$(curl -s -m 5 -o /dev/null -w '%{http_code}' "$base/healthz")" = 200 ] || fail "GET /healthz is not 200"
[ "$(curl -s -m 5 -o /dev/null -w '%{http_code}' "$base/readyz")" = 200 ] || fail "GET /readyz is not 200"
[ "$(curl -s -m 5 -o /dev/null -w '%{http_code}' "$base/api/v1/missions")" = 401 ] || fail "the API answers without a token"
curl -fsS -m 5 -H "Authorization: Bearer $token" "$base/api/v1/missions" | grep -q '"missions"' ||
  fail "the API does not answer with the token"
# The image's HEALTHCHECK command itself, on this port.
health="$(sed "s|http://127.0.0.1:8080/|$base/|" "$tmp/health.cmd")"
sh -c "$health" || fail "the Dockerfile's HEALTHCHECK command fails: $health"
ok "serve with the image's CMD${as:+ as $as}$([ "$pid1" = yes ] && echo ', PID 1'): / is the app, /healthz, /readyz, tokens, HEALTHCHECK"

kill -TERM "$pid"
rc=0
for _ in $(seq 100); do kill -0 "$outer" 2>/dev/null || break; sleep 0.1; done
kill -0 "$outer" 2>/dev/null && fail "the server did not stop within 10 s of SIGTERM"
wait "$outer" || rc=$?
server_pid=""
[ "$rc" -eq 0 ] || { cat "$tmp/serve.err" >&2; fail "the server exited with $rc on SIGTERM"; }
grep -q "serve: stopped" "$tmp/serve.err" || fail "no 'serve: stopped' in the log"
ok "SIGTERM: the server stops with exit 0"
echo "PASS"
