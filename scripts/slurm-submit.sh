#!/usr/bin/env bash
# Submits an rgoal sweep as a Slurm array of N shards and a merge job that runs when all have succeeded.
#   scripts/slurm-submit.sh CONFIG.toml OUTDIR N
# The merged files land in OUTDIR/merged, byte-identical to a single-machine sweep of CONFIG.
set -euo pipefail
config=${1:?usage: slurm-submit.sh CONFIG.toml OUTDIR N}
out=${2:?usage: slurm-submit.sh CONFIG.toml OUTDIR N}
n=${3:?usage: slurm-submit.sh CONFIG.toml OUTDIR N}
here=$(cd "$(dirname "$0")" && pwd)
rgoal=${RGOAL:-$(pwd)/target/release/rgoal}
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((n - 1))" --export=ALL,RGOAL="$rgoal" "$here/slurm-sweep.sh" "$config" "$out")
sbatch --dependency="afterok:${array}" --job-name=rgoal-merge --output="$out/merge-%j.log" \
    --wrap="'$rgoal' merge $(for k in $(seq 0 $((n - 1))); do printf "'%s/shard-%s' " "$out" "$k"; done)--out '$out/merged'"
echo "submitted array job $array ($n shards) and its merge into $out/merged"
