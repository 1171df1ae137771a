#!/usr/bin/env bash
# One shard of an rgoal sweep as a Slurm array task. Submit the whole sweep with scripts/slurm-submit.sh,
# or by hand:
#
#   sbatch --array=0-7 --cpus-per-task=4 --output=results/fig5-cluster/logs/shard-%A_%a.log \
#       scripts/slurm-sweep.sh configs/fig5.toml results/fig5-cluster
#   # when all tasks are done:
#   target/release/rgoal merge results/fig5-cluster/shard-* --out results/fig5-cluster/merged
#
# Task K of an array of N writes OUT/shard-K with --shard K/N, on the task's --cpus-per-task threads. At
# the time limit (or on scancel) Slurm sends SIGTERM: rgoal keeps every finished run, rebuilds the
# shard's files and exits 143. Resubmit the same array and each task resumes its directory.
# Set RGOAL to the rgoal binary if it is not target/release/rgoal under the submit directory.
#SBATCH --job-name=rgoal-sweep
#SBATCH --time=02:00:00
set -euo pipefail
config=${1:?usage: slurm-sweep.sh CONFIG.toml OUTDIR}
out=${2:?usage: slurm-sweep.sh CONFIG.toml OUTDIR}
k=${SLURM_ARRAY_TASK_ID:?not in a Slurm array job (SLURM_ARRAY_TASK_ID is unset)}
n=${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:?} - ${SLURM_ARRAY_TASK_MIN:-0} + 1 ))}
rgoal=${RGOAL:-${SLURM_SUBMIT_DIR:-.}/target/release/rgoal}
# exec: rgoal itself receives Slurm's SIGTERM.
exec "$rgoal" sweep --config "$config" --out "$out/shard-$k" --shard "$k/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
