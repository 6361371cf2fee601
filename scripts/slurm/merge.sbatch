#!/usr/bin/env bash
# Joins the shard databases of a campaign (after the array of shard.sbatch,
# as a dependent job) into OUT/campaign.sqlite and renders OUT/report.html.
#   sbatch --dependency=afterok:ARRAY_JOB merge.sbatch SBW OUT N
#SBATCH --job-name=sbw-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
sbw=${1:?usage: merge.sbatch SBW OUT_DIR SHARDS}
out=${2:?}
shards=${3:?}
dirs=()
for ((i = 0; i < shards; i++)); do dirs+=("$out/shard-$i"); done
exec "$sbw" campaign merge --out "$out" "${dirs[@]}"
