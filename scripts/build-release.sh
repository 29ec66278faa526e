#!/usr/bin/env bash
# Builds the release `unisat` and the browser app, and installs the runtime layout:
#   PREFIX/bin/unisat                      the executable
#   PREFIX/bin/web/                        the built browser app, beside the binary, where
#                                          `unisat serve` looks by default (--web-root)
#   PREFIX/share/unisat/scenarios/*.json   the built-in scenarios (also embedded in the binary),
#                                          as files to copy and edit (`--scenario FILE`)
# The one build script of docker/Dockerfile and CI: the image runs all of it, and
# tests/docker/test_packaging.sh runs the layout phase on the build tree ctest runs in.
#
#   scripts/build-release.sh PREFIX                     configure, build, install the layout
#   scripts/build-release.sh --configure-only           configure only
#   scripts/build-release.sh --layout-only BUILD PREFIX install the layout from a built tree
#
# Environment: BUILD_DIR, the build folder (default: build-release in the repository),
# JOBS, parallel build jobs (default: nproc). The build dependencies must be installed
# (scripts/setup.sh, or the Dockerfile's build stage) and web/node_modules must exist (npm ci).
# Any failing step stops the script with a message naming the command.
set -euo pipefail
trap 'echo "build-release.sh: failed (exit $?) at line $LINENO: $BASH_COMMAND" >&2' ERR

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build-release}"
jobs="${JOBS:-$(nproc)}"

usage() {
  cat >&2 <<'EOF'
usage: scripts/build-release.sh PREFIX                      configure, build, install the layout
       scripts/build-release.sh --configure-only            configure only
       scripts/build-release.sh --layout-only BUILD PREFIX  install the layout from a built tree
EOF
  exit 2
}

# Release, tests off: no Catch2 needed, and nothing but `unisat` and the app is built.
configure() {
  cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF -DUNISAT_WEB=ON
}

build() {
  configure
  cmake --build "$build_dir" --target unisat web_app -j "$jobs"
}

# The runtime layout from a built tree: BUILD/unisat and BUILD/web (where the top-level
# CMakeLists.txt and web/CMakeLists.txt put them). No install() rules exist, so the files are
# copied here; a stale app or scenario set from an earlier install is replaced, not merged.
install_layout() {
  local build="$1" prefix="$2"
  if [ ! -x "$build/unisat" ] || [ ! -f "$build/web/index.html" ]; then
    echo "build-release.sh: $build is not a built tree (needs $build/unisat and $build/web/index.html:" \
         "build the targets unisat and web_app)" >&2
    exit 1
  fi
  install -d "$prefix/bin" "$prefix/share/unisat"
  install -m 0755 "$build/unisat" "$prefix/bin/unisat"
  rm -rf "$prefix/bin/web" "$prefix/share/unisat/scenarios"
  (cd "$build/web" && find . -type f -print0) | while IFS= read -r -d '' f; do
    install -D -m 0644 "$build/web/$f" "$prefix/bin/web/$f"
  done
  install -d "$prefix/share/unisat/scenarios"
  install -m 0644 "$root"/data/scenarios/*.json "$prefix/share/unisat/scenarios/"
  # The installed binary runs (its shared libraries resolve).
  "$prefix/bin/unisat" version >/dev/null
  echo "build-release.sh: runtime layout installed in $prefix"
}

case "${1:-}" in
  --configure-only)
    [ $# -eq 1 ] || usage
    configure
    ;;
  --layout-only)
    [ $# -eq 3 ] || usage
    install_layout "$2" "$3"
    ;;
  "" | -*)
    usage
    ;;
  *)
    [ $# -eq 1 ] || usage
    build
    install_layout "$build_dir" "$1"
    ;;
esac
