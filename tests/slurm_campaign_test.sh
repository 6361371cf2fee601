#!/usr/bin/env bash
# A campaign as a Slurm job array (scripts/slurm/submit_campaign.sh) on a
# single-node Slurm brought up for the test: 4 shard tasks and the dependent
# merge give the same runs, verdicts, metrics and fault windows as the same
# campaign run in one `sbw campaign`. Needs root, slurm-wlm and munge; exits
# 77 (skipped) without them.
#   slurm_campaign_test.sh SBW SOURCE_DIR PORT
set -euo pipefail
sbw=${1:?usage: slurm_campaign_test.sh SBW SOURCE_DIR PORT}
src=${2:?}
port=${3:?}
if [[ $(id -u) -ne 0 ]] || ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  echo "SKIP: needs root, slurm-wlm and munge"
  exit 77
fi

work=$(mktemp -d /tmp/sbw_slurm_test.XXXXXX)
cleanup() {
  bash "$src/scripts/slurm/stop_local_slurm.sh" "$work/slurm"
  rm -rf "$work"
}
[[ -n ${SBW_KEEP:-} ]] || trap cleanup EXIT

eval "$(SBW_SLURM_PORT=$port bash "$src/scripts/slurm/start_local_slurm.sh" "$work/slurm")"
export SLURM_CONF

# 2 variants x 6 points + 2 golden runs = 14 runs, 12 s each.
cat > "$work/campaign.yaml" << YAML
name: slurm-test
base: $src/deployment/paper.yaml
set: {duration: 12.0, components.plant.params.substeps: 5}
variants: {ftc: {}, no_ftc: {components.controller.params.fault_compensation: false}}
axes:
  eta: {path: faults.paper.params.eta, values: [0.3, 0.8]}
  u_k: {path: faults.paper.params.u_k, values: [0, 10, 30]}
report: {x: eta, y: u_k}
YAML

bash "$src/scripts/slurm/submit_campaign.sh" --wait "$sbw" "$work/campaign.yaml" "$work/slurm-out" 4
for i in 0 1 2 3; do test -s "$work/slurm-out/shard-$i/campaign.sqlite" || { echo "FAIL: shard $i made no database"; exit 1; }; done
test -s "$work/slurm-out/report.html" || { echo "FAIL: the merge job rendered no report"; cat "$work/slurm-out/slurm-merge.out"; exit 1; }

"$sbw" campaign "$work/campaign.yaml" --out "$work/local" --jobs 2 --quiet --no-report

# Everything but where and how fast each run ran.
python3 - "$work/slurm-out/campaign.sqlite" "$work/local/campaign.sqlite" << 'PY'
import sqlite3, sys
def tables(path):
    db = sqlite3.connect(path)
    cols = [r[1] for r in db.execute("PRAGMA table_info(runs)") if r[1] not in ("wall_seconds", "worker", "shard", "recording")]
    runs = db.execute(f"SELECT {', '.join(cols)} FROM runs ORDER BY scenario_hash").fetchall()
    windows = db.execute("SELECT * FROM fault_windows ORDER BY scenario_hash, fault, window").fetchall()
    return cols, runs, windows
sc, sr, sw = tables(sys.argv[1])
lc, lr, lw = tables(sys.argv[2])
assert sc == lc, f"columns differ: {sc} vs {lc}"
assert len(sr) == 14, f"the merged database has {len(sr)} runs, not 14"
assert len(sw) > 0, "no fault windows"
for a, b in zip(sr, lr):
    assert a == b, "a run differs:\n" + "\n".join(f"  {c}: {x!r} vs {y!r}" for c, x, y in zip(sc, a, b) if x != y)
assert sr == lr and sw == lw, f"{len(sr)}/{len(lr)} runs, {len(sw)}/{len(lw)} fault windows"
verdicts = sorted({r[sc.index("verdict")] for r in sr})
print(f"PASS: {len(sr)} runs and {len(sw)} fault windows identical (verdicts {verdicts})")
PY
