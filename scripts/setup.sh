#!/usr/bin/env bash
# Installs the Debian packages the build and the tests need, only those that are missing.
# Used by `make build`, `make run` and `make test`, so a fresh Debian 12 machine works.
set -euo pipefail

packages=(build-essential cmake libeigen3-dev nlohmann-json3-dev libspdlog-dev catch2)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing missing Debian packages: ${missing[*]}"
  sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
