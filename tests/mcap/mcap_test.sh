#!/usr/bin/env bash
# MCAP recordings read back by readers the project did not write:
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
# The guard (a child with the run's command line) cuts the file once the writer is gone, then ends.
for _ in $(seq 300); do
  pgrep -f -- "--out $work/killed" > /dev/null || break
  sleep 0.1
done
node "$here/check_mcap.mjs" --cut "$work/killed/recording.mcap" || fail "the killed run's MCAP file is not cut at a chunk"
# sbw recover gives the cut file its summary back: @mcap/core's indexed
# reader (Foxglove's) then reads exactly the cut file's messages.
"$SBW" recover "$work/killed/recording.mcap" --out "$work/recovered.mcap" || fail "sbw recover failed"
node "$here/check_mcap.mjs" --recovered "$work/recovered.mcap" "$work/killed/recording.mcap" ||
  fail "the recovered file is not the cut file with a summary"
# In place (the default), and a second time: nothing to do.
cp "$work/killed/recording.mcap" "$work/in_place.mcap"
"$SBW" recover "$work/in_place.mcap" > /dev/null || fail "sbw recover in place failed"
cmp -s "$work/in_place.mcap" "$work/recovered.mcap" || fail "in place and --out give different files"
"$SBW" recover "$work/in_place.mcap" | grep -q "complete already" || fail "a complete file was not recognised"
cmp -s "$work/in_place.mcap" "$work/recovered.mcap" || fail "recovering a complete file changed it"
[ -z "$(find "$work" -name '*.recovering')" ] || fail "a temporary file was left"
# A file cut anywhere (here in half, inside a record) recovers its whole
# records; the control: the checker refuses it as a recovery of the whole cut file.
head -c $(($(stat -c %s "$work/killed/recording.mcap") / 2)) "$work/killed/recording.mcap" > "$work/half.mcap"
"$SBW" recover "$work/half.mcap" > "$work/half.log" || fail "sbw recover of a file cut mid-record failed"
grep -q "ended inside a record" "$work/half.log" || fail "the dropped partial record is not reported"
node "$here/check_mcap.mjs" --recovered "$work/half.mcap" "$work/half.mcap" > /dev/null ||
  fail "the recovery of the half file is not complete"
if node "$here/check_mcap.mjs" --recovered "$work/half.mcap" "$work/killed/recording.mcap" > "$work/control2.log" 2>&1; then
  fail "the checker accepted a recovery that lost messages"
fi
grep -q "FAIL: the recovered file holds" "$work/control2.log" || { cat "$work/control2.log"; fail "the control failed for another reason"; }
echo "mcap: all passed"
