#!/usr/bin/env bash
# MCAP recordings read back by readers the project did not write (issue 11):
# the paper run recorded as CSV and as MCAP (zstd + index, lz4 without
# index, uncompressed), each MCAP file read by @mcap/core (stream and
# indexed), its messages decoded with the IDL schema it carries
# (@foxglove/omgidl-*), every value compared with the CSV (check_mcap.mjs).
# A control: a CSV with one value changed in its last digit must fail.
# Usage: mcap_test.sh SBW SOURCE_DIR
set -u
SBW=$1
SRC=$2
here=$SRC/tests/mcap
[ -d "$here/node_modules/@mcap/core" ] || { echo "FAIL: tests/mcap/node_modules missing: run scripts/setup.sh (npm ci)"; exit 1; }
work=$(mktemp -d /tmp/sbw_mcap_XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
run() {  # DIR [--set ...]
  local dir=$1
  shift
  "$SBW" run "$SRC/deployment/paper.yaml" --out "$work/$dir" --duration 6 --quiet "$@" > "$work/$dir.log" 2>&1 ||
    { cat "$work/$dir.log"; fail "sbw run $*"; }
}
run csv
set_mcap=(--set components.recorder.params.format=mcap)
run zstd "${set_mcap[@]}"
run lz4 "${set_mcap[@]}" --set components.recorder.params.compression=lz4 --set components.recorder.params.index=false
run none "${set_mcap[@]}" --set components.recorder.params.compression=none
for v in zstd lz4 none; do
  [ -s "$work/$v/recording.mcap" ] || fail "$v: no recording.mcap"
  [ ! -e "$work/$v/recording.csv" ] || fail "$v: a CSV beside the MCAP recording"
  grep -q '"rows_recorded": 6000' "$work/$v/summary.json" || fail "$v: summary does not count 6000 steps"
  echo "$v: $(stat -c %s "$work/$v/recording.mcap") bytes (CSV $(stat -c %s "$work/csv/recording.csv"))"
  node "$here/check_mcap.mjs" "$work/$v/recording.mcap" "$work/csv/recording.csv" || fail "$v: the MCAP file differs from the CSV"
done
# The control: one value of the CSV changed by a relative 1e-12 (thousands of
# ulps; an appended digit would not do - it can read back as the same double).
awk -F, -v OFS=, 'NR == 3000 { $5 = sprintf("%.17g", $5 * (1 + 1e-12)) } { print }' "$work/csv/recording.csv" > "$work/changed.csv"
if node "$here/check_mcap.mjs" "$work/zstd/recording.mcap" "$work/changed.csv" > "$work/control.log" 2>&1; then
  fail "the checker accepted a CSV with a changed value"
fi
grep -q "FAIL: .* at step 2998" "$work/control.log" || { cat "$work/control.log"; fail "the control failed for another reason"; }
# SIGKILL mid-recording (lockstep, long): the guard process cuts the file
# back to its last complete chunk; every record in it is whole.
"$SBW" run "$SRC/deployment/paper.yaml" --out "$work/killed" --duration 3000 --quiet "${set_mcap[@]}" > /dev/null 2>&1 &
pid=$!
# Kill it once it has written chunks (a fixed sleep is too short under a sanitizer or load).
for _ in $(seq 600); do
  [ -f "$work/killed/recording.mcap" ] && [ "$(stat -c %s "$work/killed/recording.mcap")" -gt 1000000 ] && break
  sleep 0.1
done
kill -KILL $pid
wait $pid 2>/dev/null
sleep 0.3  # the guard acts once the writer is gone
node "$here/check_mcap.mjs" --cut "$work/killed/recording.mcap" || fail "the killed run's MCAP file is not cut at a chunk"
echo "mcap: all passed"
