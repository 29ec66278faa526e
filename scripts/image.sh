#!/usr/bin/env bash
# `make image`: builds the container image of docker/Dockerfile on a machine without a Docker
# daemon, with Debian's buildah, then smoke-tests it. Three steps:
#
#  1. Base images. `debian:12` and `debian:12-slim` are used as they are when the local image
#     store has them; otherwise they are made here with `debootstrap --variant=minbase
#     bookworm` (from the machine's Debian mirror) and `podman import`. The slim one is the
#     same tree without /usr/share/doc, man, info and locales (and a dpkg rule that keeps
#     them out, as Debian's own slim image has).
#  2. The build: `buildah bud --isolation chroot` (no daemon, no user namespaces needed),
#     with `--ulimit nofile=1024:1024 --ulimit nproc=1024:1024` (a sandbox that refuses to
#     raise limits otherwise fails the build's first RUN) and the CA bundle of
#     NODE_EXTRA_CA_CERTS (or IMAGE_CA_FILE) passed as the build secret `extra-ca`, so that
#     `npm ci` trusts a TLS-intercepting proxy without the file ending up in any layer.
#  3. The smoke test, in a network namespace of its own (only its loopback exists, so the
#     image's CMD runs as it is, on 0.0.0.0:8080, reachable from nowhere else), with
#     `buildah run --isolation chroot`: the image's ENTRYPOINT and CMD, its tokens file
#     mounted where the CMD reads it and a volume folder at /var/lib/unisat. It checks that the
#     server runs as uid 10001, /healthz answers (also with the image's HEALTHCHECK command,
#     run inside the image), the app is served at /, a mission created over the API runs to
#     its end and is stored in the volume, SIGTERM stops the server (exit 0) with a running
#     mission marked interrupted, and a restart on the same volume keeps both missions.
#
# Environment: IMAGE_TAG (default unisat:0.1.0), IMAGE_CA_FILE (default $NODE_EXTRA_CA_CERTS;
# none: an empty secret), IMAGE_SKIP_BUILD=1 (smoke-test an image built before),
# IMAGE_BASE_ONLY=1 (only step 1), IMAGE_WORK (scratch folder, default a new one under /var/tmp). Needs root (buildah's chroot
# isolation, debootstrap, the network namespace); the packages come from scripts/setup.sh image.
set -euo pipefail
trap 'echo "image.sh: failed (exit $?) at line $LINENO: $BASH_COMMAND" >&2' ERR

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tag="${IMAGE_TAG:-unisat:0.1.0}"
ca_file="${IMAGE_CA_FILE:-${NODE_EXTRA_CA_CERTS:-}}"
image_uid=10001
log() { echo "image.sh: $*"; }
die() { echo "image.sh: FAIL: $*" >&2; exit 1; }

# ---- the smoke test's inside: runs in a network namespace of its own (see the end) ---------
if [ "${1:-}" = --smoke-inside ]; then
  work="$2"
  ip link set lo up
  vol="$work/volume"
  install -d -m 0750 -o "$image_uid" -g "$image_uid" "$vol"
  token="image-smoke-test-token-0123456789"
  printf '{"tokens": [{"name": "smoke", "token": "%s", "role": "admin"}]}\n' "$token" >"$work/tokens.json"
  chown "$image_uid:$image_uid" "$work/tokens.json"
  chmod 0600 "$work/tokens.json"
  # The image's own start command, as `docker run IMAGE` would run it.
  mapfile -t argv < <(buildah inspect --type image --format '{{range .OCIv1.Config.Entrypoint}}{{println .}}{{end}}{{range .OCIv1.Config.Cmd}}{{println .}}{{end}}' "$tag")
  [ "${#argv[@]}" -gt 1 ] || die "no ENTRYPOINT and CMD in $tag"
  health="$(buildah inspect --type image --format '{{index .Docker.Config.Healthcheck.Test 1}}' "$tag" 2>/dev/null || true)"
  log "start command: ${argv[*]}"
  ctr="$(buildah from --pull=never "$tag")"
  # The image's VOLUME would be an anonymous buildah volume mounted over the folder given with
  # -v (it did, some of the time): the working container drops it, so /var/lib/unisat is the
  # folder. The image itself keeps its VOLUME.
  buildah config --volume /var/lib/unisat- "$ctr"
  server_pid=""
  cleanup_inside() {
    if [ -n "$server_pid" ]; then
      local p
      p="$(unisat_pid 2>/dev/null || true)"
      [ -z "$p" ] || kill -KILL "$p" 2>/dev/null || true  # a killed buildah run leaves its child
      kill -KILL "$server_pid" 2>/dev/null || true
    fi
    buildah rm "$ctr" >/dev/null 2>&1 || true
  }
  trap cleanup_inside EXIT
  base="http://127.0.0.1:8080"
  auth=(-H "Authorization: Bearer $token")

  start_server() {  # $1: log file
    buildah run --isolation chroot -v "$vol:/var/lib/unisat" \
      -v "$work/tokens.json:/run/secrets/unisat-tokens.json:ro" "$ctr" -- "${argv[@]}" >"$1" 2>&1 &
    server_pid=$!
    for _ in $(seq 150); do
      curl -fsS -m 2 -o /dev/null "$base/healthz" 2>/dev/null && return 0
      kill -0 "$server_pid" 2>/dev/null || { cat "$1" >&2; die "the server exited at start"; }
      sleep 0.2
    done
    cat "$1" >&2
    die "/healthz did not answer within 30 s"
  }
  # The unisat process under buildah run (its descendants), for its uid and for SIGTERM.
  unisat_pid() {
    local p="$server_pid" c
    for _ in 1 2 3 4 5 6; do
      for c in $(ps -o pid= --ppid "$p"); do
        if [ "$(readlink "/proc/$c/exe" 2>/dev/null || true)" = /opt/unisat/bin/unisat ] ||
           [ "$(basename "$(readlink "/proc/$c/exe" 2>/dev/null || true)")" = unisat ]; then
          echo "$c"
          return 0
        fi
      done
      p="$(ps -o pid= --ppid "$p" | head -n1 | tr -d ' ')"
      [ -n "$p" ] || break
    done
    return 1
  }
  mission_state() {  # $1: id; "unreachable 0" when the server does not answer in 20 s
    curl -fsS -m 20 "${auth[@]}" "$base/api/v1/missions/$1" 2>/dev/null |
      python3 -c 'import json,sys; m=json.load(sys.stdin); print(m["state"], m["ticks"])' 2>/dev/null ||
      echo "unreachable 0"
  }

  start_server "$work/serve-1.log"
  pid="$(unisat_pid)" || die "no unisat process under buildah run"
  [ "$(ps -o uid= -p "$pid" | tr -d ' ')" = "$image_uid" ] || die "the server does not run as uid $image_uid"
  log "ok: the server runs as uid $image_uid (pid $pid)"
  [ "$(curl -s -m 5 -o /dev/null -w '%{http_code}' "$base/healthz")" = 200 ] || die "/healthz is not 200"
  [ -n "$health" ] || die "the image has no HEALTHCHECK (built without --format docker?)"
  # In a second container of the image: a second `buildah run` of the server's own container
  # undoes its mounts when it ends (the server's database then went elsewhere than the volume).
  probe="$(buildah from --pull=never "$tag")"
  buildah run --isolation chroot "$probe" -- sh -c "$health" || die "the image's HEALTHCHECK fails: $health"
  log "ok: /healthz answers, and the image's HEALTHCHECK ($health) passes inside the image"
  # The build secret (the proxy's CA) is in no layer of the image.
  buildah run --isolation chroot "$probe" -- sh -c 'test ! -e /run/secrets/extra-ca' ||
    die "the build secret extra-ca is in the image"
  buildah rm "$probe" >/dev/null
  curl -fsS -m 5 "$base/" | grep -q '<main id="app">' || die "GET / does not serve the browser app"
  log "ok: the browser app is served at /"
  [ "$(curl -s -m 5 -o /dev/null -w '%{http_code}' "$base/api/v1/missions")" = 401 ] || die "the API answers without a token"

  # A mission run to its end, stored in the volume.
  new_mission() {  # $1: JSON body
    curl -fsS -m 10 "${auth[@]}" -H 'Content-Type: application/json' -d "$1" "$base/api/v1/missions" |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'
  }
  done_id="$(new_mission '{"scenario": "base", "seed": 1, "speed": 0}')"
  curl -fsS -m 10 "${auth[@]}" -X POST "$base/api/v1/missions/$done_id/start" >/dev/null
  for _ in $(seq 300); do
    read -r state ticks < <(mission_state "$done_id")
    [ "$state" = running ] || [ "$state" = unreachable ] || break
    sleep 0.2
  done
  [ "$state" = finished ] || die "mission $done_id ended $state"
  log "ok: mission $done_id ran to its end ($ticks ticks)"
  [ "$(stat -c %u "$vol/unisat.db")" = "$image_uid" ] || die "the database in the volume is not uid $image_uid's"

  # A mission running when SIGTERM comes (one tick per second).
  run_id="$(new_mission '{"scenario": "base", "seed": 2, "speed": 1}')"
  curl -fsS -m 10 "${auth[@]}" -X POST "$base/api/v1/missions/$run_id/start" >/dev/null
  sleep 2
  read -r state ticks < <(mission_state "$run_id")
  [ "$state" = running ] || die "mission $run_id is $state, expected running"
  kill -TERM "$pid"
  rc=0
  for _ in $(seq 150); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.2; done
  kill -0 "$server_pid" 2>/dev/null && die "the server did not stop within 30 s of SIGTERM"
  wait "$server_pid" || rc=$?
  server_pid=""
  [ "$rc" -eq 0 ] || { cat "$work/serve-1.log" >&2; die "buildah run exited with $rc after SIGTERM"; }
  grep -q "serve: stopped" "$work/serve-1.log" || die "no 'serve: stopped' in the server's log"
  rows="$(sqlite3 "file:$vol/unisat.db?mode=ro" "SELECT id || ' ' || state || ' ' || ticks FROM missions ORDER BY id" 2>/dev/null ||
          sqlite3 "$vol/unisat.db" "SELECT id || ' ' || state || ' ' || ticks FROM missions ORDER BY id")"
  echo "$rows" | grep -q "^$done_id finished " || die "the volume's database does not hold $done_id finished: $rows"
  echo "$rows" | grep -q "^$run_id interrupted " || die "the volume's database does not hold $run_id interrupted: $rows"
  log "ok: SIGTERM stopped the server (exit 0); the volume holds: $(echo "$rows" | tr '\n' ';')"

  # A restart on the same volume keeps them.
  start_server "$work/serve-2.log"
  read -r state ticks < <(mission_state "$done_id")
  [ "$state" = finished ] || die "after the restart $done_id is $state"
  read -r state2 ticks2 < <(mission_state "$run_id")
  [ "$state2" = interrupted ] || die "after the restart $run_id is $state2"
  stored="$(curl -fsS -m 10 "${auth[@]}" "$base/api/v1/missions/$done_id/ticks?from=0&to=1000000&limit=1000" |
            python3 -c 'import json,sys; print(len(json.load(sys.stdin)["ticks"]))')"
  [ "$stored" = "$ticks" ] || die "after the restart $done_id has $stored stored ticks of $ticks"
  log "ok: restarted on the same volume: $done_id finished with its $ticks ticks, $run_id interrupted at $ticks2"
  pid="$(unisat_pid)" || die "no unisat process after the restart"
  kill -TERM "$pid"
  wait "$server_pid" || die "the restarted server did not stop cleanly"
  server_pid=""
  log "PASS: smoke test of $tag"
  exit 0
fi

[ "$(id -u)" -eq 0 ] || die "needs root (buildah --isolation chroot, debootstrap, a network namespace)"
bash "$root/scripts/setup.sh" image

work="${IMAGE_WORK:-$(mktemp -d /var/tmp/unisat-image.XXXXXX)}"
mkdir -p "$work"
chmod 0755 "$work"
cleanup() { rm -rf "$work/rootfs" "$work/rootfs-slim"; }
trap cleanup EXIT

# ---- 1. base images ------------------------------------------------------------------------
have_image() { podman image exists "$1" 2>/dev/null; }
import_tree() {  # $1 tree, $2 name: imported as localhost/NAME, tagged docker.io/library/NAME too
  tar --numeric-owner --xattrs -C "$1" --exclude=./dev/* --exclude=./proc/* --exclude=./sys/* -cf - . |
    podman import --quiet --change 'CMD ["bash"]' - "localhost/$2" >/dev/null
  podman tag "localhost/$2" "docker.io/library/$2"
  log "base image $2 imported"
}
if have_image docker.io/library/debian:12 && have_image docker.io/library/debian:12-slim; then
  log "base images debian:12 and debian:12-slim are present"
else
  mirror="$(sed -n 's/^URIs: *\(http[^ ]*debian\)$/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n1)"
  mirror="${mirror:-http://deb.debian.org/debian}"
  log "making the base images with debootstrap --variant=minbase bookworm from $mirror"
  t0=$SECONDS
  debootstrap --variant=minbase bookworm "$work/rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    { tail -n 30 "$work/debootstrap.log" >&2; die "debootstrap failed"; }
  # As Debian's images: apt keeps no package cache, its lists are removed after each install.
  rm -rf "$work/rootfs/var/cache/apt/archives/"*.deb "$work/rootfs/var/lib/apt/lists/"*
  import_tree "$work/rootfs" debian:12
  cp -a "$work/rootfs" "$work/rootfs-slim"
  rm -rf "$work/rootfs-slim/usr/share/doc/"* "$work/rootfs-slim/usr/share/man/"* \
         "$work/rootfs-slim/usr/share/info/"* "$work/rootfs-slim/usr/share/locale/"*
  cat >"$work/rootfs-slim/etc/dpkg/dpkg.cfg.d/slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
EOF
  import_tree "$work/rootfs-slim" debian:12-slim
  log "base images made in $((SECONDS - t0)) s"
fi

[ "${IMAGE_BASE_ONLY:-0}" != 1 ] || exit 0

# ---- 2. the build --------------------------------------------------------------------------
if [ "${IMAGE_SKIP_BUILD:-0}" != 1 ]; then
  secret="$work/extra-ca.pem"
  if [ -n "$ca_file" ]; then
    [ -r "$ca_file" ] || die "IMAGE_CA_FILE / NODE_EXTRA_CA_CERTS: cannot read $ca_file"
    cp "$ca_file" "$secret"
  else
    : >"$secret"  # no extra CA: npm uses its own
  fi
  log "building $tag from docker/Dockerfile (buildah bud --isolation chroot)"
  t0=$SECONDS
  # --format docker: the OCI image format has no HEALTHCHECK (buildah drops it with a warning).
  (cd "$root" && buildah bud --isolation chroot --pull=never --layers --format docker \
     --ulimit nofile=1024:1024 --ulimit nproc=1024:1024 \
     --secret "id=extra-ca,src=$secret" \
     -f docker/Dockerfile -t "$tag" .)
  rm -f "$secret"
  log "built $tag in $((SECONDS - t0)) s"
fi

# ---- 3. the smoke test, in a network namespace with only a loopback ------------------------
t0=$SECONDS
unshare --net --fork -- env IMAGE_TAG="$tag" bash "$root/scripts/image.sh" --smoke-inside "$work"
log "smoke test passed in $((SECONDS - t0)) s"
[ -n "${IMAGE_WORK:-}" ] || rm -rf "$work"  # kept when it fails: the servers' logs are in it
