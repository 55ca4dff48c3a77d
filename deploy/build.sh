#!/usr/bin/env bash
# Configures and builds Reckon in ./build (warnings are errors, as in CI).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${RECKON_BUILD_DIR:-build}
# RECKON_DEBUG_INFO=lines: line tables only (-g1) instead of full debug information, as
# deploy/test.sh builds. RECKON_UNITY_BUILD=OFF: one translation unit per file (the default here is
# ON, batches of eight files: a cold build in about a third less CPU time, see docs/testing.md).
# RECKON_CMAKE_ARGS: extra configure arguments (words without spaces).
# Set either way, so that a build directory follows the mode it was last built in.
debug_flag=-g
if [ "${RECKON_DEBUG_INFO:-full}" = lines ]; then debug_flag=-g1; fi
flags=("-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 $debug_flag -DNDEBUG")
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRECKON_WARNINGS_AS_ERRORS=ON \
  -DRECKON_UNITY_BUILD="${RECKON_UNITY_BUILD:-ON}" \
  "${flags[@]}" ${RECKON_CMAKE_ARGS:-} >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
