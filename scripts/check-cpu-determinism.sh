#!/usr/bin/env bash
# Results must not depend on the CPU features a binary was built for or runs on: a shard run on another
# machine must give the same bytes. This builds rgoal twice, for the baseline x86-64 target and with
# -C target-cpu=native (AVX2/AVX-512 and FMA where the CPU has them, which the compiler may use for
# any loop it vectorises), runs the same small sweep with each (calls, thought-mode, pre-training and a
# beta schedule included), and compares every output file byte for byte.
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
for f in journal.jsonl runs.csv summary.csv episodes.csv status.csv metrics.csv; do
    cmp "$work/baseline/$f" "$work/native/$f"
done
echo "cpu determinism: the baseline and target-cpu=native builds wrote identical files"
