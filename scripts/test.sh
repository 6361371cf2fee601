#!/usr/bin/env bash
# The test command (also what CI runs): install packages, build, lint (the
# format, and clang-tidy on an idle CPU beside the tests: scripts/lint.sh),
# run every test with CTest on 2 cores, list the tests that were skipped and
# why, then fuzz the deployment loader and the MCAP reader briefly.
# Benchmarks are built but not run (docs/benchmarks/).
#
# Usage: scripts/test.sh [--repeat N | --stress]
#   --repeat N  run the CTest suite N times, each with a fresh temporary
#               directory (TMPDIR), and print per test that ever failed how
#               often; no fuzzing
#   --stress    run the suite once with two busy loops per core beside it
#               (stress-ng); no fuzzing
#
# The DDS tests use DDS domains 10-79 of this host (each test its own, so that
# two run at once): another DDS application on those domains can disturb them.
# A test whose condition this host cannot provide (root, a real-time loop
# that kept up) is skipped with its measured reason; the list is printed.
set -euo pipefail
cd "$(dirname "$0")/.."

repeat=1
stress=false
while (($#)); do
  case "$1" in
    --repeat)
      [[ ${2:-} =~ ^[1-9][0-9]*$ ]] || { echo "test.sh: --repeat needs a count >= 1" >&2; exit 2; }
      repeat=$2
      shift 2
      ;;
    --stress) stress=true; shift ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

bash scripts/setup.sh
bash scripts/build.sh

results=$(mktemp -d /tmp/sbw_ctest_XXXXXX)
stressor=""
stop_stress() { [[ -z $stressor ]] || kill "$stressor" 2> /dev/null || true; }
trap stop_stress EXIT
if $stress; then
  cpus=$(nproc)
  echo "test.sh: stress-ng: $((2 * cpus)) busy loops beside the suite ($cpus CPUs)"
  stress-ng --cpu $((2 * cpus)) --cpu-method loop --quiet &
  stressor=$!
fi

lint_failed=false
tidy=""
if ((repeat == 1)) && ! $stress; then
  bash scripts/lint.sh --format || lint_failed=true
  # clang-tidy takes minutes of CPU; at SCHED_IDLE it runs on what the tests
  # leave idle (they sleep much of their time), and any test thread preempts it.
  chrt --idle 0 bash scripts/lint.sh --tidy > "$results/tidy.log" 2>&1 &
  tidy=$!
fi

failed_runs=0
for ((i = 1; i <= repeat; i++)); do
  ((repeat == 1)) || echo "test.sh: run $i of $repeat"
  tmp=$(mktemp -d /tmp/sbw_tests_XXXXXX)  # every test's output directories, fresh each run
  status=0
  (cd build && TMPDIR=$tmp ctest -j2 --output-on-failure --timeout 600 --output-junit "$results/run$i.xml") ||
    status=$?
  if ((status == 0)); then rm -rf "$tmp"; else
    failed_runs=$((failed_runs + 1))
    echo "test.sh: run $i failed; its tests' directories are kept in $tmp"
  fi
done
stop_stress
/usr/bin/python3 scripts/ctest_outcomes.py "$results"/run*.xml
if [[ -n $tidy ]]; then
  wait "$tidy" || lint_failed=true
  cat "$results/tidy.log"
fi
rm -rf "$results"
if ((failed_runs > 0)); then
  echo "test.sh: $failed_runs of $repeat runs of the suite failed"
  exit 1
fi
if ((repeat == 1)) && ! $stress; then
  # A short fuzzing run of the deployment loader and the MCAP reader (libFuzzer,
  # ASan+UBSan; own build directory): 15 s here, scripts/fuzz.sh 60 for the bounded run.
  bash scripts/fuzz.sh 15
fi
if $lint_failed; then
  echo "test.sh: the tests passed, the lint did not (scripts/lint.sh, above)"
  exit 1
fi
