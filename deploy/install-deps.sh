#!/usr/bin/env bash
# Installs what Reckon needs to build, test and run on Debian 12, skipping what is there.
# Safe to run again; needs root (or sudo) only when something is missing.
#   deploy/install-deps.sh          everything
#   deploy/install-deps.sh build    only what configuring and building needs; deploy/test.sh
#                                   installs the rest (Chromium, clang) beside the gcc build
set -euo pipefail

group=${1:-all}
case "$group" in
  build | all) ;;
  *) echo "install-deps: unknown group '$group' (build or all)" >&2; exit 2 ;;
esac

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libboost-dev libboost-system-dev nlohmann-json3-dev libsqlite3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libgpiod-dev libssl-dev libcli11-dev zlib1g-dev
)
# Node.js drives the browser test, and CMake looks for it when it configures the tests; keep an
# installed Node (it may be newer than Debian's). npm is not needed: deploy/fetch-browser-deps.sh
# fetches the one locked package (Debian's npm would bring about 400 packages).
command -v node >/dev/null 2>&1 || packages+=(nodejs)
# What only the tests and the sanitizer build use at run time: the browser, curl for the one npm
# tarball, sqlite3 and systemd-analyze for the tests, clang for the libFuzzer build.
if [ "$group" = all ]; then
  packages+=(chromium curl sqlite3 systemd clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: everything is installed ($group)"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps: run as root or install sudo" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
