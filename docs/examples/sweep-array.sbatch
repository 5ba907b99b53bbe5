#!/bin/bash
# One shard of a boxfish sweep per task of a SLURM job array.
#
#   jid=$(sbatch --parsable sweep-array.sbatch)
#   sbatch --dependency=afterok:"$jid" sweep-merge.sbatch
#
# Submit from a folder on a file system that every node sees: each task
# writes shards/shard-I.csv and shards/shard-I.sweep.toml below the folder
# the job was submitted from. A task that failed or was killed is rerun on
# its own with `sbatch --array=I sweep-array.sbatch`; the sweep resumes the
# shard from the rows already in its CSV.
#
# The shard count N is fixed here (not taken from SLURM_ARRAY_TASK_COUNT),
# so that resubmitting a single task still runs shard I of the same N.
# To change it, change --array and SHARDS together, here or with
# `sbatch --array=1-8 --export=ALL,SHARDS=8 sweep-array.sbatch`.
#
# BOXFISH may name the binary (default: `boxfish` on the PATH).
#SBATCH --job-name=boxfish-sweep
#SBATCH --array=1-4
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=slurm-sweep-%A_%a.out

set -euo pipefail

N=${SHARDS:-4}
if (( SLURM_ARRAY_TASK_ID < 1 || SLURM_ARRAY_TASK_ID > N )); then
    echo "array task ${SLURM_ARRAY_TASK_ID} is outside shards 1..${N}" >&2
    exit 2
fi
BOXFISH=${BOXFISH:-boxfish}

# boxfish does not create the folder of an output file.
mkdir -p shards

echo "shard ${SLURM_ARRAY_TASK_ID}/${N} of job ${SLURM_ARRAY_JOB_ID} on $(hostname)"
"$BOXFISH" sweep forward \
    --grid f=0.5:3:0.5 --grid K_T=10,20,30 --duration 60 \
    --shard "${SLURM_ARRAY_TASK_ID}/${N}" \
    --out "shards/shard-${SLURM_ARRAY_TASK_ID}.csv" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}"
