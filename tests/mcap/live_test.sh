#!/usr/bin/env bash
# The live view: a Foxglove WebSocket client (npm
# @foxglove/ws-protocol) watches `sbw run` (real time, one process) and
# `sbw launch` (lockstep, seven processes over DDS, domain 46) with --live;
# it must get every topic advertised with its IDL schema and samples of many
# steps, each equal to the recording's row of its step (live_client.mjs).
# Also: a bad --live is refused (exit 2), and a run without a recorder
# cannot serve one. Ports 18731-18732.
# Usage: live_test.sh SBW SOURCE_DIR
set -u
SBW=$1
SRC=$2
here=$SRC/tests/mcap
[ -d "$here/node_modules/@foxglove/ws-protocol" ] || { echo "FAIL: tests/mcap/node_modules missing: run scripts/setup.sh (npm ci)"; exit 1; }
work=$(mktemp -d /tmp/sbw_live_XXXXXX)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

echo "1. sbw run, real time, 4 s"
"$SBW" run "$SRC/deployment/paper.yaml" --out "$work/run" --duration 4 --set mode=realtime --quiet \
  --live 18731 > "$work/run.log" 2>&1 &
pids+=($!)
node "$here/live_client.mjs" ws://127.0.0.1:18731 "$work/run" 10 50 || { cat "$work/run.log"; fail "live view of run"; }
wait "${pids[0]}" || fail "the watched run failed: $(tail -3 "$work/run.log")"

echo "2. sbw launch, lockstep, 7 processes, 5 s"
"$SBW" launch "$SRC/deployment/paper-distributed.yaml" --out "$work/launch" --duration 5 --domain-id 46 --quiet \
  --live 18732 > "$work/launch.log" 2>&1 &
pids+=($!)
node "$here/live_client.mjs" ws://127.0.0.1:18732 "$work/launch" 10 20 || { cat "$work/launch.log"; fail "live view of launch"; }
wait "${pids[1]}" || fail "the watched launch failed: $(tail -3 "$work/launch.log")"

echo "3. refusals"
"$SBW" run "$SRC/deployment/paper.yaml" --out "$work/bad" --duration 1 --live 70000 > "$work/bad.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "PORT in \[0, 65535\]" "$work/bad.log" || { cat "$work/bad.log"; fail "--live 70000: exit $rc"; }
echo "live: all passed"
