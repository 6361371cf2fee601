#!/usr/bin/env bash
# sbw replay: every component of the paper run, replayed against
# the inputs its MCAP recording holds, gives outputs bit-identical to the
# recorded ones; a changed controller gain gives a reported difference
# (exit 1) from the first step on; a CSV-recorded run and an unknown
# component are refused with a clear message (exit 2).
# Usage: replay_test.sh SBW SOURCE_DIR
set -u
SBW=$1
SRC=$2
work=$(mktemp -d /tmp/sbw_replay_XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$SBW" run "$SRC/deployment/paper.yaml" --out "$work/run" --duration 8 --quiet \
  --set components.recorder.params.format=mcap > /dev/null || fail "the recorded run"
for c in reference plant sensor observer controller fault_injector; do
  "$SBW" replay "$work/run" --component "$c" > "$work/$c.log" 2>&1
  rc=$?
  cat "$work/$c.log" | head -4
  [ $rc = 0 ] || fail "replay of $c: exit $rc"
  grep -q "differ" "$work/$c.log" && fail "replay of $c reports a difference"
  grep -q "8000 of 8000 steps bit-identical" "$work/$c.log" || fail "replay of $c did not compare 8000 steps"
  [ -s "$work/run/replay-$c/replay.csv" ] || fail "no replay.csv for $c"
done
# A new gain c_1: 10 -> 10.5. The command differs from step 0 on.
"$SBW" replay "$work/run" --component controller --set 'components.controller.params.c=[10.5, 20.0]' \
  --out "$work/gain" > "$work/gain.log" 2>&1
rc=$?
head -6 "$work/gain.log"
[ $rc = 1 ] || fail "a changed gain: exit $rc, expected 1 (outputs differ)"
grep -q "command: 8000 of 8000 steps differ, the first at step 0; largest |difference| .* in u_m" "$work/gain.log" ||
  fail "the changed gain's difference is not reported"
grep -q "command step 0 (t = 0.000 s): u_m -106.57788265367738 -> " "$work/gain.log" || fail "no step-by-step difference"
head -1 "$work/gain/replay.csv" | grep -q "command.u_m,command.u_m.recorded" || fail "replay.csv lacks the columns"
# Refusals.
"$SBW" run "$SRC/deployment/paper.yaml" --out "$work/csv" --duration 1 --quiet > /dev/null
"$SBW" replay "$work/csv" --component plant > "$work/csv.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "recorded as CSV" "$work/csv.log" || { cat "$work/csv.log"; fail "a CSV run: exit $rc"; }
"$SBW" replay "$work/run" --component steering > "$work/name.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "no such component.*components: .*controller" "$work/name.log" ||
  { cat "$work/name.log"; fail "an unknown component: exit $rc"; }
echo "replay: all passed"
