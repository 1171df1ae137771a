#!/usr/bin/env bash
# Measures how cost grows with the map and with S and T: one thread, one agent at a time (--batch 1),
# the fast kernel, and prints the
# README's table in Markdown. About a minute on a 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/rgoal
row() { # label, then throughput flags
    local label=$1; shift
    "$bin" throughput --threads 1 --batch 1 --json "$@" | python3 -c "
import json, sys
d = json.load(sys.stdin)
print(f\"| $label | {d['steps_per_second']/1e6:.1f} | {d['virtual_transitions_per_second']/1e6:.2f} | {d['q_table_bytes_per_agent']/1024:,.0f} |\")"
}
echo "| setting (1 thread, kernel) | M real steps/s | M virtual transitions/s | Q table and weights per agent (KiB) |"
echo "|---|---|---|---|"
row "paper maze (329 cells, 20 landmarks), S = 4" --map maps/paper-fig4.txt --depth 4 --agents 2 --steps 3000000
row "large-100 (7,276 cells, 50 landmarks), S = 4" --map maps/large-100.txt --depth 4 --agents 2 --steps 3000000
row "large-200 (29,370 cells, 100 landmarks), S = 4" --map maps/large-200.txt --depth 4 --agents 1 --steps 3000000
row "paper maze, S = 0" --map maps/paper-fig4.txt --depth 0 --agents 2 --steps 3000000
row "paper maze, S = 1" --map maps/paper-fig4.txt --depth 1 --agents 2 --steps 3000000
row "paper maze, S = 100" --map maps/paper-fig4.txt --depth 100 --agents 2 --steps 3000000
row "paper maze, S = 100, P = 2000, T = 1" --map maps/paper-fig4.txt --depth 100 --pretrain 2000 --think 1 --agents 2 --steps 3000000
row "paper maze, S = 100, P = 2000, T = 10" --map maps/paper-fig4.txt --depth 100 --pretrain 2000 --think 10 --agents 2 --steps 3000000
row "paper maze, S = 100, P = 2000, T = 100" --map maps/paper-fig4.txt --depth 100 --pretrain 2000 --think 100 --agents 1 --steps 3000000
