#!/usr/bin/env bash
# Submits a campaign to Slurm: a job array of SHARDS tasks (one shard each,
# scripts/slurm/shard.sbatch) and a merge job that runs when all succeeded
# (scripts/slurm/merge.sbatch). Prints the two job ids; --wait blocks until
# the merge has finished and exits with its status.
#   bash scripts/slurm/submit_campaign.sh [--wait] [--cpus-per-task C] SBW FILE OUT SHARDS
# SBW is the path of the sbw binary, visible on every node (as are FILE and
# OUT: a shared filesystem). Output of the jobs: OUT/slurm-*.out.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
wait_flag=()
cpus=1
while [[ $# -gt 0 && $1 == --* ]]; do
  case $1 in
    --wait) wait_flag=(--wait); shift ;;
    --cpus-per-task) cpus=${2:?}; shift 2 ;;
    *) echo "submit_campaign.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ $# -ne 4 ]]; then
  echo "usage: submit_campaign.sh [--wait] [--cpus-per-task C] SBW CAMPAIGN_FILE OUT_DIR SHARDS" >&2
  exit 2
fi
sbw=$(realpath "$1")
file=$(realpath "$2")
mkdir -p "$3"
out=$(realpath "$3")
shards=$4
[[ -x $sbw ]] || { echo "submit_campaign.sh: $sbw is not an executable" >&2; exit 2; }
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "submit_campaign.sh: SHARDS must be a positive integer, not '$shards'" >&2; exit 2; }
# Fail here, not in N array tasks, if the campaign file is wrong.
"$sbw" campaign "$file" --shard "0/$shards" --dry-run

array=$(sbatch --parsable --array="0-$((shards - 1))" --cpus-per-task="$cpus" \
  --output="$out/slurm-shard-%a.out" "$here/shard.sbatch" "$sbw" "$file" "$out" "$shards")
array=${array%%;*}
echo "shards: job array $array ($shards tasks)"
merge=$(sbatch --parsable "${wait_flag[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$out/slurm-merge.out" "$here/merge.sbatch" "$sbw" "$out" "$shards") || {
  status=$?
  echo "merge job failed (status $status); see $out/slurm-merge.out and $out/slurm-shard-*.out" >&2
  exit "$status"
}
merge=${merge%%;*}
echo "merge: job $merge (after $array)"
