#!/usr/bin/env bash
# Results must not depend on the CPU features a binary was built for or runs on: a shard run on another
# machine must give the same bytes. This builds rgoal twice, for the baseline x86-64 target and with
# -C target-cpu=native (AVX2/AVX-512 and FMA where the CPU has them, which the compiler may use for
# any loop it vectorises), runs the same small sweep with each (calls, thought-mode, pre-training and a
# beta schedule included), and with the baseline build once more on every lane width the processor has
# (RGOAL_LANES: the kernel's draws in SSE2, AVX2 or AVX-512, chosen at run time), and compares every
# output file byte for byte.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/sweep.toml" <<'TOML'
map = "maps/paper-fig4.txt"
steps = 200_000
bin = 10_000
seeds = 2
depth = [0, 4, 100]
think = [0, 10]
pretrain = 50
beta_schedule = ["constant", "geometric"]
beta_end = 4.0
TOML
for flavour in baseline native; do
    if [ "$flavour" = native ]; then flags="-C target-cpu=native"; else flags=""; fi
    RUSTFLAGS="$flags" cargo build --release --quiet --target-dir "target/cpu-$flavour"
    "target/cpu-$flavour/release/rgoal" sweep --config "$work/sweep.toml" --out "$work/$flavour" --quiet
done
files="journal.jsonl runs.csv summary.csv episodes.csv status.csv metrics.csv"
for f in $files; do
    cmp "$work/baseline/$f" "$work/native/$f"
done
widths=""
for lanes in portable avx2 avx512; do
    if ! RGOAL_LANES=$lanes "target/cpu-baseline/release/rgoal" sweep --config "$work/sweep.toml" \
        --out "$work/lanes-$lanes" --quiet 2> "$work/lanes-$lanes.err"; then
        if grep -q "this processor cannot run" "$work/lanes-$lanes.err"; then
            continue
        fi
        cat "$work/lanes-$lanes.err" >&2
        exit 1
    fi
    for f in $files; do
        cmp "$work/baseline/$f" "$work/lanes-$lanes/$f"
    done
    widths="$widths $lanes"
done
echo "cpu determinism: the baseline and target-cpu=native builds, and the lane widths$widths, wrote identical files"
