#!/usr/bin/env bash
# Results survive a full disk and a stop signal:
#   1. the disk fills up during the recording: exit 4, the message names
#      recording.csv and the errno text, the CSV ends at a complete row with
#      every row whole, summary.json is complete, no temporary file is left;
#   2. the disk is full before anything is written: exit 4 naming the file,
#      nothing half-written;
#   3. SIGTERM during a run: a complete summary, the CSV at a row boundary, no
#      RUNNING marker;
#   4. a second run into the same directory removes the first one's summary at
#      start: killed (SIGKILL) part-way, it leaves RUNNING and no stale summary;
#   5. SIGKILL of a lockstep run at three moments: the recording ends at a row
#      boundary every time (the RowBoundaryGuard cuts a half-written row);
#   6-8. the same for `launch` over DDS (domain 67, lockstep): a full disk (exit 4 naming
#      the recorder and the file, every process file complete), SIGTERM (a
#      complete "interrupted" summary), SIGKILL of the launcher (no process
#      left, no stale summary, the CSV at a row boundary, JSON complete or absent);
#   9. a full disk with the recorder after the run, filled by the processes'
#      logs: exit 4, a complete summary naming the log that filled it (its
#      space set aside at the start), the recording empty or at a row boundary;
#  10. SIGKILL of the recorder's process mid-launch: exit 4, the summary names
#      it, the merged CSV at a row boundary.
# Needs root for the small tmpfs; exits 77 (skipped) otherwise.
# Usage: file_safety_test.sh SBW SOURCE_DIR
set -u
SBW=$1
SRC=$2
[ "$(id -u)" = 0 ] || { echo "skip: needs root for mount -t tmpfs"; exit 77; }
work=$(mktemp -d /tmp/sbw_files_XXXXXX)
mnt=$work/small
mkdir -p "$mnt"
mount -t tmpfs -o size=3m tmpfs "$mnt" || { echo "skip: cannot mount a tmpfs"; exit 77; }
cleanup() { umount "$mnt" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# CSV: ends with a newline, every row has the header's number of fields.
check_csv() {
  local f=$1
  [ -s "$f" ] || fail "$f is empty or missing"
  [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ] || fail "$f does not end at a row boundary"
  awk -F, 'NR == 1 { n = NF; next } NF != n { print "row " NR " has " NF " fields, header " n; bad = 1; exit }
           END { exit bad }' "$f" || fail "$f has a partial row"
}
check_json() {  # complete JSON, or absent
  [ ! -e "$1" ] || python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$1" || fail "$1 is not complete JSON"
}
no_temporaries() {
  local left
  left=$(find "$1" -name '*.tmp*' | head -1)
  [ -z "$left" ] || fail "temporary file left: $left"
}

echo "1. disk full during the recording (3 MB for a 20 MB recording)"
"$SBW" run "$SRC/deployment/paper.yaml" --out "$mnt/run" --quiet > "$work/1.log" 2>&1
rc=$?
cat "$work/1.log"
[ $rc = 4 ] || fail "exit $rc, expected 4"
grep -q "$mnt/run/recording.csv: No space left on device" "$work/1.log" || fail "the message does not name the file and errno"
check_csv "$mnt/run/recording.csv"
[ -s "$mnt/run/summary.json" ] || fail "no summary after the recording was cut back"
check_json "$mnt/run/summary.json"
grep -q '"outcome": "failed"' "$mnt/run/summary.json" || fail "summary does not say failed"
[ ! -e "$mnt/run/RUNNING" ] || fail "RUNNING left beside a summary"
no_temporaries "$mnt"
rows=$(($(wc -l < "$mnt/run/recording.csv") - 1))
grep -q "\"rows_recorded\": $rows" "$mnt/run/summary.json" || fail "summary's rows_recorded is not the $rows rows in the file"
echo "   ok: $rows complete rows kept"
rm -rf "$mnt/run"

echo "2. disk full before the first file"
dd if=/dev/zero of="$mnt/filler" bs=1k count=3072 2>/dev/null  # fills the tmpfs (dd stops at ENOSPC)
"$SBW" run "$SRC/deployment/paper.yaml" --out "$mnt/run2" --quiet > "$work/2.log" 2>&1
rc=$?
cat "$work/2.log"
[ $rc = 4 ] || fail "exit $rc, expected 4"
grep -q "No space left on device" "$work/2.log" || fail "no errno text"
grep -q "$mnt/run2/" "$work/2.log" || fail "the message does not name the file"
check_json "$mnt/run2/summary.json"
no_temporaries "$mnt"
rm -f "$mnt/filler"
echo "   ok"

# Waits (60 s at most) until FILE holds more than BYTES: the run is recording,
# whatever the load of the machine (fixed sleeps failed under a full suite).
wait_for_recording() {
  local file=$1 bytes=${2:-50000}
  for _ in $(seq 600); do
    [ -f "$file" ] && [ "$(stat -c %s "$file")" -gt "$bytes" ] && return 0
    sleep 0.1
  done
  fail "$file did not grow past $bytes bytes within 60 s"
}

# Starts COMMAND... (output to LOG), sends SIGNAL once DIR/recording.csv is
# being written plus DELAY s; sets rc to its exit status.
signal_when_recording() {
  local dir=$1 signal=$2 log=$3 delay=$4
  shift 4
  "$@" > "$log" 2>&1 &
  local pid=$!
  wait_for_recording "$dir/recording.csv"
  sleep "$delay"
  kill "-$signal" $pid
  wait $pid 2>/dev/null
  rc=$?
}

# A paced (real-time) run into DIR, sent SIGNAL while it records; sets rc.
run_and_signal() {
  signal_when_recording "$1" "$2" "$3" 0.5 \
    "$SBW" run "$SRC/deployment/paper.yaml" --out "$1" --duration 600 --set mode=realtime --quiet
}

# After SIGTERM (rc set): exit 4, the CSV at a row boundary, every JSON
# complete, the summary saying interrupted, no RUNNING marker.
check_interrupted() {
  local dir=$1 log=$2
  [ $rc = 4 ] || { tail "$log"; fail "exit $rc after SIGTERM, expected 4 (interrupted)"; }
  check_csv "$dir/recording.csv"
  check_all_json "$dir"
  grep -q '"kind": "interrupted"' "$dir/summary.json" || fail "$dir/summary.json does not say interrupted"
  [ ! -e "$dir/RUNNING" ] || fail "RUNNING left after a complete summary"
  echo "   ok"
}
check_all_json() { for f in "$1"/*.json "$1"/processes/*.json; do [ -e "$f" ] && check_json "$f"; done; true; }

echo "3. SIGTERM during a run"
run_and_signal "$work/run3" TERM "$work/3.log"
check_interrupted "$work/run3" "$work/3.log"

echo "4. a new run removes the old summary at start; SIGKILL leaves RUNNING"
rm -f "$work/run3/recording.csv"  # (run 3's: wait for run 4's own; its summary stays to be removed)
run_and_signal "$work/run3" KILL "$work/4.log"
[ ! -e "$work/run3/summary.json" ] || fail "the first run's summary sits beside the second run's recording"
[ -e "$work/run3/RUNNING" ] || fail "no RUNNING marker after a killed run"
grep -q "sbw run" "$work/run3/RUNNING" || fail "RUNNING does not say what runs"
echo "   ok"
echo "5. SIGKILL of a lockstep run mid-recording, three times"
for delay in 0 0.2 0.4; do
  signal_when_recording "$work/run5" KILL "$work/5.log" $delay \
    "$SBW" run "$SRC/deployment/paper.yaml" --out "$work/run5" --duration 3000 --quiet
  # The guard process (a child with the run's command line) cuts the file once the writer is gone, then ends.
  for _ in $(seq 300); do
    pgrep -f -- "--out $work/run5" > /dev/null || break
    sleep 0.1
  done
  check_csv "$work/run5/recording.csv"
  echo "   ok after ${delay} s: $(($(wc -l < "$work/run5/recording.csv") - 1)) complete rows"
  rm -rf "$work/run5"
done

LAUNCH=("$SBW" launch "$SRC/deployment/paper-distributed.yaml" --domain-id 67 --quiet)
no_process_left() {  # none of the launch's processes still runs (bounded wait)
  for _ in $(seq 50); do
    pgrep -f -- "--out $1" > /dev/null || pgrep -f -- "$1/" > /dev/null || return 0
    sleep 0.1
  done
  pgrep -af -- "$1" ; fail "processes of $1 still run 5 s after the launcher died"
}
echo "6. launch: disk full during the recording"
"${LAUNCH[@]}" --out "$mnt/launch" > "$work/6.log" 2>&1
rc=$?
tail -3 "$work/6.log"
[ $rc = 4 ] || fail "launch exit $rc, expected 4"
grep -q "stopped by 'recorder'.*$mnt/launch/recording.csv: No space left on device" "$work/6.log" ||
  fail "the launcher does not name the recorder, the file and the errno"
check_csv "$mnt/launch/recording.csv"
check_all_json "$mnt/launch"
[ -s "$mnt/launch/summary.json" ] || fail "no summary after a full disk"
[ "$(ls "$mnt/launch/processes" | wc -l)" = 7 ] || fail "not every process left its result file"
[ ! -e "$mnt/launch/RUNNING" ] || fail "RUNNING left beside a summary"
no_temporaries "$mnt"
echo "   ok"
rm -rf "$mnt/launch"

# Lockstep: a 7-process real-time run on a loaded 2-core machine can
# diverge on held commands before the signal, which is not what
# this test is about.
echo "7. launch: SIGTERM during a (lockstep) run"
signal_when_recording "$work/launch" TERM "$work/7.log" 0.5 "${LAUNCH[@]}" --out "$work/launch" --duration 600
check_interrupted "$work/launch" "$work/7.log"

echo "8. launch: SIGKILL of the launcher, into the directory of run 7"
rm -f "$work/launch/recording.csv"  # (run 7's: wait for run 8's own)
signal_when_recording "$work/launch" KILL "$work/8.log" 0.5 "${LAUNCH[@]}" --out "$work/launch" --duration 600
no_process_left "$work/launch"
check_csv "$work/launch/recording.csv"
check_all_json "$work/launch"
[ ! -e "$work/launch/summary.json" ] || fail "run 7's summary sits beside run 8's recording"
[ -e "$work/launch/RUNNING" ] || fail "no RUNNING marker after a killed launch"
no_temporaries "$work/launch"
echo "   ok"
echo "9. launch: disk full with the recorder after the run (the processes' logs fill it)"
"${LAUNCH[@]}" --out "$mnt/after" --set dds.observers=after_run > "$work/9.log" 2>&1
rc=$?
tail -4 "$work/9.log"
[ $rc = 4 ] || fail "launch exit $rc, expected 4"
# The summary's space was set aside at the start: it is complete, says failed and names the full file.
# Which file that is depends on the timing: a process's outputs spool, or the
# recorder's first write after the run, when a spool that hit the disk's end
# at a later step left no space for it (the earliest step is the cause).
[ -s "$mnt/after/summary.json" ] || fail "no summary after a full disk"
check_all_json "$mnt/after"
python3 - "$mnt/after/summary.json" <<'PY' || fail "the summary does not name the file that filled the disk"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["outcome"] == "failed", s["outcome"]
m = s["message"]
assert "No space left on device" in m and (".outputs.mcap" in m or "/after/recording.csv" in m), m
PY
grep -q "stopped by '[a-z_]*':.*No space left on device" "$work/9.log" || fail "the launch's summary does not name the cause"
[ ! -s "$mnt/after/recording.csv" ] || check_csv "$mnt/after/recording.csv"
[ ! -e "$mnt/after/RUNNING" ] || fail "RUNNING left beside a summary"
no_temporaries "$mnt"
echo "   ok"
rm -rf "$mnt/after"

echo "10. launch: SIGKILL of the recorder's process mid-run"
"${LAUNCH[@]}" --out "$work/killed" --duration 600 --set dds.input_timeout=2 > "$work/10.log" 2>&1 &
launcher=$!
wait_for_recording "$work/killed/recording.csv" 500000
recorder=$(pgrep -o -f -- "process recorder --deployment .* --out $work/killed") || fail "no recorder process"
kill -KILL "$recorder"
wait $launcher
rc=$?
tail -3 "$work/10.log"
[ $rc = 4 ] || fail "launch exit $rc after its recorder was killed, expected 4"
python3 - "$work/killed/summary.json" <<'PY' || fail "the summary does not say the recorder was killed"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["outcome"] == "failed" and s["stopped_by"] == "recorder" and "signal 9" in s["message"], s
PY
# Its row-boundary guard (recording/row_boundary_guard.h) cut the file; the launcher waited for the guard.
check_csv "$work/killed/recording.csv"
check_all_json "$work/killed"
no_process_left "$work/killed"
echo "   ok"

echo "file safety: all passed"
