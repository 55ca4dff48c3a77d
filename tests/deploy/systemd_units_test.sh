#!/usr/bin/env bash
# The shipped systemd units (deploy/pi/*.service) with the built binaries in ExecStart: each must
# pass `systemd-analyze verify`, set a descriptor limit, and stay at an exposure level of at most
# 4.0 by `systemd-analyze security` (an unhardened unit scores about 9.6).
# Usage: systemd_units_test.sh UNIT_DIR GATEWAY_BIN NODE_BIN
set -euo pipefail
unit_dir=$1 gateway_bin=$2 node_bin=$3
command -v systemd-analyze >/dev/null || { echo "systemd-analyze is missing (Debian package systemd)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for unit in reckon-gateway reckon-node; do
  bin=$gateway_bin
  [ "$unit" = reckon-node ] && bin=$node_bin
  sed "s|/usr/local/bin/$unit|$bin|" "$unit_dir/$unit.service" >"$work/$unit.service"
  if ! out=$(systemd-analyze verify "$work/$unit.service" 2>&1) || [ -n "$out" ]; then
    echo "FAIL $unit: systemd-analyze verify: $out"; status=1
  fi
  grep -q '^LimitNOFILE=' "$work/$unit.service" || { echo "FAIL $unit: no LimitNOFILE"; status=1; }
  if ! systemd-analyze security --offline=yes --threshold=40 "$work/$unit.service" >"$work/security.txt" 2>&1; then
    echo "FAIL $unit: exposure above 4.0: $(grep 'Overall exposure' "$work/security.txt")"; status=1
  else
    echo "ok $unit: $(grep 'Overall exposure' "$work/security.txt")"
  fi
done
exit $status
