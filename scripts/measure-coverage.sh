#!/usr/bin/env bash
# Measures the coverage of every "95%" interval of the mean on real rgoal runs: a pool of SEEDS seeds
# (default 200) of the paper's agent (S = 4, 3M steps) stands for the truth at four windows (2.01M,
# 2.51M, 2.71M and 3.0M steps: the transition, where seeds that converged and seeds that did not mix,
# and the end), and 2,000 subsets of 3, 5, 10 and 30 seeds are drawn from it.
#   scripts/measure-coverage.sh [OUT] [SEEDS]
# Prints a Markdown table (the README's). About a minute on 2 cores for 200 seeds; the sweep in OUT is
# resumed if it is there.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/coverage-pool}
seeds=${2:-200}
cargo build --release --quiet
rgoal=target/release/rgoal
mkdir -p "$out"
cat > "$out/pool.toml" <<TOML
map = "maps/paper-fig4.txt"
depth = 4
seeds = $seeds
TOML
"$rgoal" sweep --config "$out/pool.toml" --out "$out/sweep" --quiet
"$rgoal" coverage "$out/sweep" --steps 2010000,2510000,2710000,3000000
