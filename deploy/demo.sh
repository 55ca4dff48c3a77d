#!/usr/bin/env bash
# Installs everything, builds, and runs a gateway with two simulated nodes on this machine.
# Open the printed URL; Ctrl-C stops everything. Data goes to ./demo-data (kept between runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
build_dir=${RECKON_BUILD_DIR:-build}
http=${RECKON_HTTP:-127.0.0.1:8080}
air=${RECKON_AIR:-127.0.0.1:1700}
data=${RECKON_DEMO_DATA:-demo-data}
region=${RECKON_REGION:-eu868}
mkdir -p "$data"

# Each simulated node gets its own AES key, provisioned as on real hardware: keygen writes a
# 0600 file per node (never overwriting one), the gateway trusts the directory, the node loads
# its file. Kept in the data directory, so frame counters and keys stay together across runs.
mkdir -p "$data/keys" "$data/node-1" "$data/node-2"
for id in 1 2; do
  [ -f "$data/keys/node-$id.json" ] || "$build_dir/gateway/reckon-gateway" keygen --node-id "$id" --output "$data/keys/node-$id.json"
done

pids=()
stop() {
  trap - INT TERM EXIT
  echo
  echo "demo: stopping"
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap stop INT TERM EXIT

"$build_dir/gateway/reckon-gateway" serve --http "$http" --air "$air" --db "$data/reckon.db" --web web --keys "$data/keys" &
pids+=($!)
# Wait for the gateway to answer before the nodes start sending.
for _ in $(seq 50); do
  curl -fsS "http://$http/api/stats" >/dev/null 2>&1 && break
  kill -0 "${pids[0]}" 2>/dev/null || { echo "demo: the gateway did not start (is $http or $air in use? set RECKON_HTTP / RECKON_AIR)" >&2; exit 1; }
  sleep 0.2
done
"$build_dir/node/reckon-node" run --air "$air" --imu sim:square-4 --key "$data/keys/node-1.json" --http 127.0.0.1:0 \
  --token demo --log-dir "$data/node-1" --seed 1 --region "$region" &
pids+=($!)
"$build_dir/node/reckon-node" run --air "$air" --imu sim:triangle-4 --key "$data/keys/node-2.json" --http 127.0.0.1:0 \
  --token demo --log-dir "$data/node-2" --seed 2 --region "$region" &
pids+=($!)

echo
echo "demo: dashboard at http://$http/  (Ctrl-C to stop)"
wait -n "${pids[@]}" || true
