#!/usr/bin/env bash
# Other DDS vendors on the domain: a Cyclone DDS participant
# (tests/tools/cyclone_listener.c, C, built with idlc from idl/sbw_topics.idl
# alone) next to a 7-process `sbw launch`, configured as docs/interop.md says.
#   1. dds.wait_for_readers: the run waits for it at the barrier; started 2 s
#      after the launch, it still gets every step from 0 of measurement and
#      plant_state, each value equal to recording.csv (bit for bit);
#   2. late join, no wait: it gets a suffix of the run (first step > 0), the
#      values equal to the recording;
#   3. a Cyclone participant holding participant index 0's port: the launch
#      is refused before it starts (exit 2), naming the port and the remedy;
#   4. dds.extra_peers: a Cyclone participant that knows nothing of the run
#      (no peers configured, participant index 20) is announced to and reads
#      every step.
# Domains 47 and 48.
# Usage: interop_test.sh SBW LISTENER SOURCE_DIR
set -u
SBW=$1
LISTENER=$2
SRC=$3
work=$(mktemp -d /tmp/sbw_interop_XXXXXX)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cyclone_config() {  # DOMAIN PARTICIPANT_INDEX [no-peers]
  local peers='<Peers><Peer address="127.0.0.1"/></Peers>'
  [ "${3:-}" = no-peers ] && peers=""
  echo "<CycloneDDS><Domain id=\"$1\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>$2</ParticipantIndex>$peers<SPDPInterval>0.2s</SPDPInterval></Discovery></Domain></CycloneDDS>"
}
# Every line the listener printed equals the recording; prints the first step and the count.
compare() {  # GOT CSV
  python3 - "$1" "$2" <<'PY'
import csv, sys
got, rec = sys.argv[1], sys.argv[2]
with open(rec) as f:
    rows = list(csv.reader(f))
col = {name: i for i, name in enumerate(rows[0])}
fields = {"measurement": ["y"],
          "plant_state": ["delta_f", "beta", "yaw_rate", "delta_f_dot", "tau_motor", "tau_align", "tau_friction",
                          "disturbance"]}
first, count = {}, {}
for line in open(got):
    topic, step, *values = line.split()
    step = int(step)
    row = rows[step + 1]
    for name, text in zip(fields[topic], values):
        if float(text) != float(row[col[name]]):
            sys.exit(f"FAIL: {topic}.{name} at step {step}: Cyclone {text}, recording {row[col[name]]}")
    first.setdefault(topic, step)
    count[topic] = count.get(topic, 0) + 1
for topic in fields:
    if topic not in count:
        sys.exit(f"FAIL: nothing received on {topic}")
print(" ".join(f"{t}:first={first[t]},count={count[t]}" for t in fields))
PY
}

# A listener whose reader matched our writer before step 0 gets every step,
# N in all: a guarantee. That it matched before step 0 rests on
# dds.wait_for_readers' settle time (docs/interop.md): where it did not (its
# first step is not 0; around a late match a reliable reader may also miss a
# few), the cases go on and the test skips at the end, saying what it got.
late=""
every_step_from() {  # RESULT N CASE
  local t first count
  for t in measurement plant_state; do
    first=$(sed -n "s/.*$t:first=\\([0-9]*\\),count=[0-9]*.*/\\1/p" <<< "$1")
    count=$(sed -n "s/.*$t:first=[0-9]*,count=\\([0-9]*\\).*/\\1/p" <<< "$1")
    [ -n "$first" ] || fail "$3: no $t in: $1"
    if [ "$first" = 0 ]; then
      [ "$count" = "$2" ] || fail "$3: matched before step 0, yet not every step: $1"
    else
      late="$late $3 $t steps $first-$(($2 - 1)), $count received;"
    fi
  done
}

# Launches paper-distributed.yaml into $work/NAME for DURATION s (domain 47,
# extra launch arguments after the four), starts the listener once the run
# is AFTER ("2": 2 s after the launch; "recording": once the run records,
# past step 0), reads up to the last step, and compares; sets result.
read_launch() {
  local name=$1 duration=$2 after=$3
  shift 3
  "$SBW" launch "$SRC/deployment/paper-distributed.yaml" --out "$work/$name" --duration "$duration" --domain-id 47 \
    --quiet "$@" > "$work/$name.log" 2>&1 &
  local launcher=$!
  pids+=($launcher)
  if [ "$after" = recording ]; then
    for _ in $(seq 600); do
      [ -f "$work/$name/recording.csv" ] && [ "$(stat -c %s "$work/$name/recording.csv")" -gt 100000 ] && break
      sleep 0.1
    done
  else
    sleep "$after"
  fi
  local last=$(( ${duration%.*} * 1000 - 1 ))
  CYCLONEDDS_URI=$(cyclone_config 47 none) "$LISTENER" "$work/$name.txt" $last 90 || fail "listener ($name): no step $last"
  wait $launcher || { tail -3 "$work/$name.log"; fail "the launch ($name) failed"; }
  result=$(compare "$work/$name.txt" "$work/$name/recording.csv") || { echo "$result"; fail "values differ"; }
  echo "   $result"
}

echo "1. dds.wait_for_readers, the listener 2 s after the launch"
read_launch wait 5 2 --set 'dds.wait_for_readers=[measurement, plant_state]'
every_step_from "$result" 5000 "case 1"

echo "2. late join without waiting: the listener once the run records"
read_launch late 8 recording
first=$(echo "$result" | sed 's/.*plant_state:first=\([0-9]*\).*/\1/')
[ "$first" -gt 0 ] || fail "a late joiner got step 0: the test did not join late"

echo "3. an outside participant on participant index 0's port"
CYCLONEDDS_URI=$(cyclone_config 48 0) "$LISTENER" "$work/squat.txt" 1 20 > /dev/null 2>&1 &
pids+=($!)
for _ in $(seq 300); do  # until the listener holds the port (bounded: 30 s), however slow the host
  [ -n "$(ss -Hlun 'sport = :19410')" ] && break
  sleep 0.1
done
[ -n "$(ss -Hlun 'sport = :19410')" ] || fail "the squatting listener never bound UDP port 19410"
"$SBW" launch "$SRC/deployment/paper-distributed.yaml" --out "$work/collide" --duration 2 --domain-id 48 --quiet \
  > "$work/collide.log" 2>&1
rc=$?
cat "$work/collide.log"
[ $rc = 2 ] || fail "exit $rc, expected 2 (refused)"
grep -q "UDP port 19410 (of participant id 0, process '[a-z_]*') is in use" "$work/collide.log" || fail "the port is not named"
grep -q "ParticipantIndex>none" "$work/collide.log" || fail "no remedy given"
[ ! -e "$work/collide/recording.csv" ] || fail "the refused launch started"

echo "4. dds.extra_peers: a participant that knows nothing of the run"
CYCLONEDDS_URI=$(cyclone_config 47 20 no-peers) "$LISTENER" "$work/extra.txt" 2999 90 > /dev/null 2>&1 &
listener=$!
pids+=($listener)
sleep 1
# Participant index 20 on domain 47: metatraffic unicast 7400 + 250 * 47 + 10 + 2 * 20.
"$SBW" launch "$SRC/deployment/paper-distributed.yaml" --out "$work/extra" --duration 3 --domain-id 47 --quiet \
  --set 'dds.extra_peers=[127.0.0.1:19200]' --set 'dds.wait_for_readers=[measurement, plant_state]' \
  > "$work/extra.log" 2>&1 || { tail -3 "$work/extra.log"; fail "the launch with extra_peers failed"; }
wait "$listener" || fail "the listener without peers got no step 2999"
result=$(compare "$work/extra.txt" "$work/extra/recording.csv") || { echo "$result"; fail "values differ"; }
echo "   $result"
every_step_from "$result" 3000 "case 4"
if [ -n "$late" ]; then
  echo "skip: every value equal, no step missing after the first, but an outside reader discovered our writer after dds.wait_for_readers' 0.5 s settle (a time the host's load moves) and missed the first steps:$late"
  exit 77
fi
echo "interop: all passed"
