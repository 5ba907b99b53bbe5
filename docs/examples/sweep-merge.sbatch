#!/bin/bash
# Join the shards written by sweep-array.sbatch into sweep.csv (and
# sweep.sweep.toml). Submit it to start once every array task succeeded:
#
#   jid=$(sbatch --parsable sweep-array.sbatch)
#   sbatch --dependency=afterok:"$jid" sweep-merge.sbatch
#
# Submit it from the same folder as the array. `boxfish sweep merge` refuses
# (and this job fails) when a shard is missing, a grid point has no row or
# two rows, or a shard's last line is torn; the message names the file and
# the line. Rerun that shard (`sbatch --array=I sweep-array.sbatch`), then
# submit this job again.
#
# BOXFISH may name the binary (default: `boxfish` on the PATH).
#SBATCH --job-name=boxfish-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=slurm-merge-%j.out

set -euo pipefail

N=${SHARDS:-4}
BOXFISH=${BOXFISH:-boxfish}

shards=()
for ((i = 1; i <= N; i++)); do
    shards+=("shards/shard-${i}.csv")
done

"$BOXFISH" sweep merge "${shards[@]}" --out sweep.csv
