#!/usr/bin/env bash
# Runs an rgoal sweep as N shards at once with GNU parallel (or xargs -P if parallel is not installed),
# then merges them:
#   scripts/parallel-sweep.sh CONFIG.toml OUTDIR N
# Across machines with a shared file system, give GNU parallel the hosts, for example:
#   seq 0 7 | parallel -S host1,host2 "cd $PWD && target/release/rgoal sweep --config CONFIG.toml \
#       --out OUTDIR/shard-{} --shard {}/8 --quiet"
# and then run the merge line below. Killed shards resume when the same command is run again.
set -euo pipefail
config=${1:?usage: parallel-sweep.sh CONFIG.toml OUTDIR N}
out=${2:?usage: parallel-sweep.sh CONFIG.toml OUTDIR N}
n=${3:?usage: parallel-sweep.sh CONFIG.toml OUTDIR N}
rgoal=${RGOAL:-target/release/rgoal}
threads=${THREADS_PER_SHARD:-1}
mkdir -p "$out"
if command -v parallel >/dev/null 2>&1; then
    seq 0 $((n - 1)) | parallel -j "$n" --halt now,fail=1 \
        "$rgoal" sweep --config "$config" --out "$out/shard-{}" --shard "{}/$n" --threads "$threads" --quiet
else
    seq 0 $((n - 1)) | xargs -P "$n" -I{} \
        "$rgoal" sweep --config "$config" --out "$out/shard-{}" --shard "{}/$n" --threads "$threads" --quiet
fi
shards=()
for k in $(seq 0 $((n - 1))); do shards+=("$out/shard-$k"); done
"$rgoal" merge "${shards[@]}" --out "$out/merged"
