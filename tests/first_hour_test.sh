#!/usr/bin/env bash
# The rough edges a new user hit in their first hour, one check each, so
# that none comes back: the command line, the errors a mistyped or misplaced
# argument gets, the live view of a lockstep run, a refused secure launch,
# the report and plot scripts on the wrong directory, an interrupted run.
# Every command's output is also checked for a Python traceback, a C++
# "what():" or "terminate called".
#   first_hour_test.sh SBW SOURCE_DIR
set -uo pipefail
sbw=${1:?usage: first_hour_test.sh SBW SOURCE_DIR}
src=${2:?}
work=$(mktemp -d /tmp/sbw_first_hour.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$src" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect CODE NAME CMD...: runs CMD, output in $work/NAME.log; checks the exit code and the absence of crashes.
expect() {
  local code=$1 name=$2
  shift 2
  "$@" > "$work/$name.log" 2>&1
  local got=$?
  [[ $got == "$code" ]] || fail "$name: exit $got, expected $code: $(tail -3 "$work/$name.log")"
  if grep -qE 'Traceback \(most recent call last\)|what\(\):|terminate called' "$work/$name.log"; then
    fail "$name: crashed: $(grep -m1 -E 'Traceback|what\(\)|terminate called' "$work/$name.log")"
  fi
}
# says NAME TEXT: the output of NAME contains TEXT.
says() { grep -qF -- "$2" "$work/$1.log" || fail "$1: does not say '$2': $(head -3 "$work/$1.log")"; }

# --- the command line (item 7) ----------------------------------------------------------------
# --set takes one value: the deployment after it stays the positional.
expect 0 set_then_positional "$sbw" run --set duration=0.2 deployment/paper.yaml --out "$work/set" --quiet
expect 2 unknown_command "$sbw" runn
says unknown_command "unknown command 'runn'"
expect 0 version "$sbw" --version
grep -qE '^sbw [0-9]+\.[0-9]+\.[0-9]+' "$work/version.log" || fail "version: $(cat "$work/version.log")"
expect 0 help "$sbw" --help
says help "Exit codes: 0 completed inside the funnel"
expect 2 run_of_campaign "$sbw" run deployment/campaigns/compensation.yaml --out "$work/c"
says run_of_campaign "is a campaign file: run it with \`sbw campaign"
expect 2 campaign_of_deployment "$sbw" campaign deployment/paper.yaml --out "$work/d"
says campaign_of_deployment "is a deployment file: run it with \`sbw run"
[[ ! -e $work/c && ! -e $work/d ]] || fail "a refused command left an output directory"

# --- overrides and wiring (item 9) ------------------------------------------------------------
expect 2 unknown_component "$sbw" run deployment/paper.yaml --out "$work/u" --set components.plantt.params.substeps=3
says unknown_component "unknown component 'plantt' (components:"
[[ ! -e $work/u ]] || fail "unknown_component: left $work/u"

# --- the live view of a lockstep run is paced (item 2) ---------------------------------------
port=$((20000 + RANDOM % 20000))
start=$(date +%s.%N)
"$sbw" run deployment/paper.yaml --out "$work/live" --duration 2 --live "127.0.0.1:$port" --quiet > "$work/live.log" 2>&1 &
live=$!
connected=no
for _ in $(seq 1 40); do
  if (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null; then connected=yes; break; fi
  sleep 0.05
done
wait $live
live_code=$?
elapsed=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')
[[ $live_code == 0 ]] || fail "live: exit $live_code: $(tail -3 "$work/live.log")"
[[ $connected == yes ]] || fail "live: nothing listened on port $port while the run ran"
# Paced to real time: 2 s simulated take at least 2 s (a host can only make it slower).
awk -v e="$elapsed" 'BEGIN { exit !(e >= 1.9) }' || fail "live: 2 s simulated in $elapsed s: not paced"

# --- an interrupted run says by what (item 10) ----------------------------------------------
"$sbw" run deployment/paper.yaml --out "$work/int" --duration 20 --live "127.0.0.1:$((port + 1))" > "$work/int.log" 2>&1 &
int=$!
for _ in $(seq 1 100); do [[ -e $work/int/RUNNING ]] && break; sleep 0.05; done
sleep 0.3
kill -INT $int
wait $int
int_code=$?
[[ $int_code == 4 ]] || fail "interrupted run: exit $int_code, expected 4"
says int "interrupted by SIGINT"
grep -q "stopped by ''" "$work/int.log" && fail "interrupted run: says \"stopped by ''\""
[[ ! -e $work/int/RUNNING ]] || fail "interrupted run: RUNNING left behind"
[[ -s $work/int/summary.json ]] || fail "interrupted run: no summary.json"

# --- sbw run of a DDS deployment says it runs in one process (item 10) -----------------------
expect 0 run_of_dds "$sbw" run deployment/paper-distributed.yaml --out "$work/dds" --duration 0.1 --quiet
says run_of_dds "sbw run runs every component in this process"

# --- a secure launch without its files is refused before anything starts (item 5) -----------
expect 2 missing_security "$sbw" launch deployment/paper-secure.yaml --out "$work/sec" \
  --set dds.security.directory="$work/nonexistent"
says missing_security "$work/nonexistent does not exist; create them with: sbw security init"
n=$(grep -c "does not exist" "$work/missing_security.log")
[[ $n == 1 ]] || fail "missing_security: the error printed $n times"
grep -q "launching" "$work/missing_security.log" && fail "missing_security: says 'launching' before refusing"
[[ ! -e $work/sec ]] || fail "missing_security: left $work/sec"

# --- the report and the plots on the wrong directory (item 8) --------------------------------
expect 2 report_of_run "$sbw" report "$work/set"
says report_of_run "is not a campaign directory"
[[ ! -e $work/set/campaign.sqlite ]] || fail "report_of_run: created a database in the run directory"
expect 2 report_of_nothing "$sbw" report "$work/missing"
expect 0 mcap_run "$sbw" run deployment/paper.yaml --out "$work/mcap" --duration 0.2 --quiet \
  --set components.recorder.params.format=mcap
expect 2 plot_of_mcap scripts/plot_run.py "$work/mcap"
says plot_of_mcap "recorded as MCAP"
expect 0 plot_of_csv scripts/plot_run.py "$work/set" --out "$work/plots"

# --- the campaign's progress speaks in verdicts (item 6) -------------------------------------
expect 0 campaign "$sbw" campaign deployment/campaigns/compensation.yaml --out "$work/camp" --jobs 2
grep -E '^campaign: [0-9]+/[0-9]+ runs' "$work/campaign.log" | grep -q "failed" &&
  fail "campaign: the progress line counts 'failed' runs: $(grep -m1 failed "$work/campaign.log")"
says campaign "diverged"
expect 0 campaign_again "$sbw" campaign deployment/campaigns/compensation.yaml --out "$work/camp" --jobs 2
says campaign_again "34 stored before"

if ((failures > 0)); then
  echo "$failures checks failed"
  exit 1
fi
echo "first hour: every check passed"
