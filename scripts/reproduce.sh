#!/usr/bin/env bash
# Runs the section 5 deployments and regenerates the figures.
# Usage: scripts/reproduce.sh [--duration S] [--out DIR] [--build DIR]
#   default: the full 30 s, figures into docs/reproduction/, runs into runs/reproduction/.
# Writes: tracking_error.png, states.png, control.png, comparison.png (see scripts/plot_run.py)
# summary-*.json of the runs (working, no FTC, as published, PID, ADRC) and
# comparison.md, the baseline table (scripts/compare_runs.py), and table2.md/.json, the paper's
# Table 2 measured by the benchmark binary (scripts/table2.py; with --duration: one quick repetition).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
duration=""
out="$root/docs/reproduction"
build="$root/build"
while [[ $# -gt 0 ]]; do
  case $1 in
    --duration) duration="--duration $2"; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
runs="$out/runs"
[[ $out == "$root/docs/reproduction" ]] && runs="$root/runs/reproduction"
mkdir -p "$out" "$runs"
sbw="$build/sbw"
[[ -x $sbw ]] || { echo "no $sbw: run scripts/build.sh first" >&2; exit 1; }

for d in paper paper-no-ftc paper-no-dsc paper-as-published baseline-pid baseline-adrc; do
  echo "== $d"
  rc=0
  # shellcheck disable=SC2086
  # From the repository root, so that summary.json names deployment/X.yaml, not this machine's path.
  (cd "$root" && "$sbw" run "deployment/$d.yaml" --out "$runs/$d" --quiet $duration) || rc=$?
  # The published design diverges by design (exit code 3): documented, not an error here.
  if [[ $rc -ne 0 && ! ( $d == paper-as-published && $rc -eq 3 ) ]]; then exit $rc; fi
  cp "$runs/$d/summary.json" "$out/summary-$d.json"
done
/usr/bin/python3 "$root/scripts/plot_run.py" "$runs/paper" --out "$out" --compare "$runs/paper-no-ftc"
/usr/bin/python3 "$root/scripts/compare_runs.py" --out "$out/comparison.md" \
  "PPC, working variant=$runs/paper" "PPC without fault compensation=$runs/paper-no-ftc" \
  "PPC without DSC (exact derivatives)=$runs/paper-no-dsc" \
  "PPC as published=$runs/paper-as-published" "PID=$runs/baseline-pid" "linear ADRC=$runs/baseline-adrc"
if [[ -n $duration ]]; then table2_args=(--repetitions 1 --min-time 0.01); else table2_args=(); fi
echo "== Table 2 (benchmark)"
/usr/bin/python3 "$root/scripts/table2.py" --bench "$build/bench_paper_scenario" --out "$out" "${table2_args[@]}"
