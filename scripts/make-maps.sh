#!/usr/bin/env bash
# Regenerates the seeded scaling maps in maps/. The same flags always give the same bytes, so anyone can
# make more: change --width/--height/--landmarks/--seed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/rgoal
"$bin" genmap --width 100 --height 100 --landmarks 50 --seed 1 --out maps/large-100.txt
"$bin" genmap --width 200 --height 200 --landmarks 100 --seed 2 --out maps/large-200.txt
echo "wrote maps/large-100.txt and maps/large-200.txt"
