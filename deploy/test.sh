#!/usr/bin/env bash
# Installs everything, builds, and runs every test: the GoogleTest suites, the end-to-end
# integration tests with the real binaries, the dashboard in headless Chromium, the shipped
# systemd units, and then a clang build under AddressSanitizer + UndefinedBehaviorSanitizer that
# runs the fuzz targets (libFuzzer) and the unit and integration suites (SANITIZED_SUITES below).
# Prints how long each stage took at the end, pass or fail, so that a slow one is seen.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${RECKON_BUILD_DIR:-build}
san_dir=${RECKON_SANITIZE_BUILD_DIR:-build-sanitize}
jobs=$(nproc)

stage_names=()
stage_seconds=()
started=$SECONDS
clang_pid=
install_pid=
report() {
  local rc=$?
  # A clang build still running beside a failed ctest goes with it (its own process group). An
  # install still running is waited for, never killed: dpkg must not stop half-way.
  [ -n "$clang_pid" ] && kill -- "-$clang_pid" 2>/dev/null
  [ -n "$install_pid" ] && wait "$install_pid" 2>/dev/null
  printf '\ndeploy/test.sh: stage times\n'
  for i in "${!stage_names[@]}"; do printf '  %-46s %5d s\n' "${stage_names[$i]}" "${stage_seconds[$i]}"; done
  printf '  %-46s %5d s%s\n' "total" $((SECONDS - started)) "$([ $rc -ne 0 ] && echo "  (failed, exit $rc)")"
}
trap report EXIT
stage() {
  local name=$1 t0=$SECONDS
  shift
  echo "== $name"
  "$@"
  stage_names+=("$name")
  stage_seconds+=($((SECONDS - t0)))
}

# What the build needs first; the rest (Chromium and clang, most of the download) installs beside
# the gcc build, which keeps both cores busy while apt mostly waits on the network and the disk.
stage "install dependencies (to build)" bash deploy/install-deps.sh build
mkdir -p "$build_dir"
install_log="$build_dir/install-rest.log"
bash deploy/install-deps.sh all >"$install_log" 2>&1 &
install_pid=$!
wait_for_install() {
  local rc=0
  wait "$install_pid" || rc=$?
  install_pid=
  cat "$install_log"
  return $rc
}
# Line tables are all a failing test's backtrace needs; full debug information (-g) costs about a
# sixth of a file's compile time (websocket_session_test.cpp: 74 s with -g, 61 s with -g1) and
# more of the link; the code generated is the same. The browser test must be configured, not
# quietly left out for want of Node.js.
stage "build (gcc, warnings are errors)" env RECKON_DEBUG_INFO=lines \
  RECKON_CMAKE_ARGS="-DRECKON_REQUIRE_BROWSER_TEST=ON ${RECKON_CMAKE_ARGS:-}" bash deploy/build.sh
stage "install dependencies (the rest, beside the build)" wait_for_install
# The browser test's only npm dependency, at the version and sha512 the lock file pins.
stage "playwright-core (browser test)" bash deploy/fetch-browser-deps.sh

# clang with ASan + UBSan in every library (and libFuzzer's coverage, RECKON_FUZZ_INSTRUMENT): the
# fuzz targets run a short fixed-seed session each, and the suites below run again with every
# memory and undefined-behaviour error fatal.
SANITIZED_SUITES=(reckon_wire_tests reckon_hw_tests reckon_gateway_tests reckon_node_tests reckon_integration_tests)
# -O0 with line tables: under instrumentation a file compiles in 40-60 % less time than at -O1
# (the gateway's heaviest batch 142 -> 46 s, a test batch 119 -> 50 s), and the suites here wait
# on sockets and timers far more than they compute; reports still name file and line. The
# sanitizers' documentation suggests -O1 for speed, which this build does not need.
stage "configure (clang, sanitizers)" cmake -S . -B "$san_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O0 -gline-tables-only -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++ -DRECKON_UNITY_BUILD="${RECKON_UNITY_BUILD:-ON}" -DRECKON_SANITIZE=ON -DRECKON_FUZZ_INSTRUMENT=ON -DRECKON_WARNINGS_AS_ERRORS=ON \
  ${RECKON_CMAKE_ARGS:-}
# The clang build runs beside the gcc ctest at the lowest priority: the tests get the CPU whenever
# they want it (nice 19 weighs about 1/70 of nice 0), the build what their waits leave (the outage
# test alone waits 60 s). Its output goes to a log, shown when it is done.
san_log="$san_dir/build.log"
clang_t0=$SECONDS
setsid nice -n 19 cmake --build "$san_dir" -j"$jobs" --target reckon_fuzz_targets "${SANITIZED_SUITES[@]}" >"$san_log" 2>&1 &
clang_pid=$!
wait_for_clang() {
  local rc=0
  wait "$clang_pid" || rc=$?
  clang_pid=
  tail -n 40 "$san_log"
  echo "the clang build took $((SECONDS - clang_t0)) s from its start (beside ctest); full log: $san_log"
  return $rc
}
stage "ctest (every suite; clang builds beside it)" ctest --test-dir "$build_dir" --output-on-failure -j"$jobs" --timeout 300
stage "build (clang, sanitizers; rest after ctest)" wait_for_clang
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The fuzz targets (label fuzz: a fixed-seed libFuzzer session each) and the suites run as one
# ctest, so that neither waits for the other's last test. Only SANITIZED_SUITES were built here;
# ctest lists the others as *_NOT_BUILT. Three tests are left to the gcc run. One starts the
# gateway with 64 descriptors and uses them all up, and then the sanitizer runtime itself cannot
# get one (it checks memory through a pipe before its vptr check, and reports a valid Boost.System
# error category as "invalid vptr"). The second cuts the air for
# 60 s and checks that every fix arrives once after it: a minute and a half of waiting, the longest
# test by far, through code paths the other sanitized tests run too (the node's journal, resends,
# receipts, the gateway's duplicate check). A third simulates an hour of SF12 traffic through the
# duty-cycle planner (about a minute at -O0 under the sanitizers, the longest there); the SF7 hour
# beside it runs the same code under them in seconds.
stage "fuzz targets and suites under ASan + UBSan" ctest --test-dir "$san_dir" -LE 'browser|deploy' \
  -E '_NOT_BUILT$|UsedUpDescriptorsDoNotSpinTheGatewayAndItRecovers|StoreAndForwardFillsA60SecondOutageWithEveryFixOnce|SimulatedHourAtSf12StaysInBudgetAndQueuesTheRest' \
  --output-on-failure -j"$jobs" --timeout 600
