#!/usr/bin/env bash
# Submits an rgoal sweep as a Slurm array of N shards and a merge job that runs when all have succeeded.
#   scripts/slurm-submit.sh CONFIG.toml OUTDIR N [CPUS]
# CPUS per shard: the argument, else RGOAL_CPUS, else 2. The time limit per shard: RGOAL_TIME (Slurm's
# format, default 02:00:00). Job logs go to OUTDIR/logs. The merged files land in OUTDIR/merged,
# byte-identical to a single-machine sweep of CONFIG.
#
# A shard cut by its time limit keeps its finished runs; the merge job is then dropped (its dependency
# can never be met). Run this script again with the same arguments: every shard resumes, and a new merge
# job follows them.
set -euo pipefail
usage="usage: slurm-submit.sh CONFIG.toml OUTDIR N [CPUS]"
config=${1:?$usage}
out=${2:?$usage}
n=${3:?$usage}
cpus=${4:-${RGOAL_CPUS:-2}}
time=${RGOAL_TIME:-02:00:00}
here=$(cd "$(dirname "$0")" && pwd)
rgoal=${RGOAL:-$(pwd)/target/release/rgoal}
mkdir -p "$out/logs"
array=$(sbatch --parsable --array="0-$((n - 1))" --cpus-per-task="$cpus" --time="$time" \
    --output="$out/logs/shard-%A_%a.log" --export=ALL,RGOAL="$rgoal" "$here/slurm-sweep.sh" "$config" "$out")
merge=$(sbatch --parsable --dependency="afterok:${array}" --kill-on-invalid-dep=yes --job-name=rgoal-merge \
    --output="$out/logs/merge-%j.log" \
    --wrap="'$rgoal' merge $(for k in $(seq 0 $((n - 1))); do printf "'%s/shard-%s' " "$out" "$k"; done)--out '$out/merged'")
echo "submitted array job $array ($n shards of $cpus CPUs, time limit $time) and merge job $merge into $out/merged"
