#!/usr/bin/env bash
# Installs everything, builds, and runs every test: the GoogleTest suites, the end-to-end
# integration tests with the real binaries, and the dashboard in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
build_dir=${RECKON_BUILD_DIR:-build}
# The browser test's only npm dependency, at the version the lock file pins.
(cd tests/browser && npm ci --no-audit --no-fund --loglevel=error)
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" --timeout 300
# The wire decoder under libFuzzer (coverage, ASan, UBSan): clang builds just that target in a
# build directory of its own, and a short fixed-seed run goes with every test run.
fuzz_dir=${RECKON_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$fuzz_dir" --target wire_decoder_fuzz -j"$(nproc)"
ctest --test-dir "$fuzz_dir" -R fuzz.wire_decoder --output-on-failure
