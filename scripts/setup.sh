#!/usr/bin/env bash
# Installs the Debian packages the build and the tests need, only those that are missing
# (chromium: the browser tests drive Debian's /usr/bin/chromium headless; clang and its
# libFuzzer and sanitizer runtimes, libclang-rt-14-dev: `make fuzz`; ccache: the compiler cache
# CMakeLists.txt uses when it is installed, outside the clone, shared by every clone).
# Used by `make build`, `make run` and `make test`, so a fresh Debian 12 machine works.
#
# `scripts/setup.sh image` instead installs only what `make image` needs (scripts/image.sh):
# debootstrap for the base images, buildah to build, podman to import and tag, sqlite3 and curl
# for the smoke test.
set -euo pipefail

install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  echo "setup: installing missing Debian packages: ${missing[*]}"
  local sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

if [ "${1:-}" = image ]; then
  install_missing debootstrap buildah podman sqlite3 curl python3
  exit 0
fi

packages=(build-essential cmake libeigen3-dev nlohmann-json3-dev libspdlog-dev catch2 libboost-dev
          libsqlite3-dev libzstd-dev zlib1g-dev sqlite3 wrk curl chromium python3 python3-yaml gdal-bin clang libclang-rt-14-dev lld
          ccache)

install_missing "${packages[@]}"

# Node.js and npm for the browser app and the API tooling (web/package-lock.json). The
# machines come with Node 20; a machine without it gets Debian's.
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing Node.js and npm from Debian"
  sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends nodejs npm
fi

# npm packages exactly as locked, reinstalled when the lock file changed since the last install:
# the browser app's (web/) and the MAVLink bridge's (server/mavlink/: node-mavlink).
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
for pkg in web server/mavlink; do
  stamp="$here/$pkg/node_modules/.unisat-lock"
  if [ ! -f "$stamp" ] || ! cmp -s "$here/$pkg/package-lock.json" "$stamp"; then
    echo "setup: installing npm packages in $pkg/ (npm ci)"
    (cd "$here/$pkg" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$here/$pkg/package-lock.json" "$stamp"
  fi
done
