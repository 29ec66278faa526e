#!/usr/bin/env bash
# The Docker image's build stage runs `npm ci` and web/build.mjs on Debian 12's Node.js 18 and
# npm 9.2.0, while these machines have Node 20. This runs the same two steps with those
# versions without installing them: Debian's nodejs and libnode108 packages (and the three JS
# packages its builtins load from /usr/share/nodejs) extracted into a scratch folder, npm 9.2.0
# from the npm registry, in a private mount namespace (root only), and compares the built app
# with the one Node 20 builds from the same sources.
#   bash scripts/check-node18.sh [SCRATCH]     (default /tmp/unisat-node18)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
scratch=${1:-/tmp/unisat-node18}
version=18.20.4+dfsg-1~deb12u3  # Debian 12's (bookworm-security) at the time of writing
[ "$(id -u)" = 0 ] || { echo "check-node18: needs root (unshare -m, mount --bind)" >&2; exit 2; }

rm -rf "$scratch" && mkdir -p "$scratch/debs" "$scratch/root" "$scratch/app"
(cd "$scratch/debs" &&
  apt-get download -q "nodejs=$version" "libnode108=$version" node-acorn node-cjs-module-lexer \
    node-undici 2>&1 | grep -v '^W: Download is performed unsandboxed' || true)
for f in "$scratch"/debs/*.deb; do dpkg -x "$f" "$scratch/root"; done
(cd "$scratch" && npm pack --silent npm@9.2.0 >/dev/null && mkdir npm && tar xzf npm-9.2.0.tgz -C npm)
cp web/package.json web/package-lock.json web/build.mjs "$scratch/app/"
cp -r web/src "$scratch/app/src"

made_dir=0
[ -d /usr/share/nodejs ] || { mkdir /usr/share/nodejs; made_dir=1; }
trap '[ $made_dir = 1 ] && rmdir /usr/share/nodejs' EXIT
R="$scratch/root"
unshare -m bash -c "
  set -e
  mount --bind '$R/usr/share/nodejs' /usr/share/nodejs
  export LD_LIBRARY_PATH='$R/usr/lib/x86_64-linux-gnu'
  cd '$scratch/app'
  echo \"node \$('$R/usr/bin/node' --version), npm \$('$R/usr/bin/node' ../npm/package/bin/npm-cli.js --version)\"
  '$R/usr/bin/node' ../npm/package/bin/npm-cli.js ci --no-audit --no-fund --loglevel=error
  '$R/usr/bin/node' build.mjs '$scratch/out18'
"
(cd "$scratch/app" && node build.mjs "$scratch/out20" >/dev/null)
for f in index.html app.js app.css; do
  cmp "$scratch/out18/$f" "$scratch/out20/$f" || { echo "check-node18: $f differs from Node 20's" >&2; exit 1; }
done
echo "check-node18: npm ci and the build passed on Node 18; the app is byte-identical to Node 20's ($repo)"
