#!/usr/bin/env bash
# One shard of a campaign, as one task of a Slurm job array (submit_campaign.sh
# submits it). Task I of N runs `sbw campaign FILE --shard I/N` into
# OUT/shard-I; killed and resubmitted, a task resumes its shard's database.
#   sbatch --array=0-(N-1) shard.sbatch SBW FILE OUT N
#SBATCH --job-name=sbw-shard
#SBATCH --cpus-per-task=1
set -euo pipefail
sbw=${1:?usage: shard.sbatch SBW CAMPAIGN_FILE OUT_DIR SHARDS}
file=${2:?}
out=${3:?}
shards=${4:?}
task=${SLURM_ARRAY_TASK_ID:?run this under sbatch --array}
jobs=${SLURM_CPUS_PER_TASK:-1}
exec "$sbw" campaign "$file" --out "$out/shard-$task" --shard "$task/$shards" --jobs "$jobs" --quiet --no-report
