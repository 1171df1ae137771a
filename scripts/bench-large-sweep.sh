#!/usr/bin/env bash
# The benchmark of a large sweep of short runs, beside `cargo bench`: a sweep of RUNS runs of STEPS real
# steps each on the paper's maze (S = 4, windows of BIN steps), against `rgoal throughput` of the same
# runs (the same agents, seeds 0..RUNS, no files). It prints the sweep's wall time and real steps per
# second, their ratio to throughput's, the sweep's peak memory, and the sizes of its files:
#   scripts/bench-large-sweep.sh                 # 100,000 runs of 20,000 steps (about 4 minutes here)
#   RUNS=10000 scripts/bench-large-sweep.sh      # a quicker look
#   FORMAT=parquet scripts/bench-large-sweep.sh  # the rows in runs.parquet instead of runs.csv
# Run it from the repository after `cargo build --release`; OUT (default a temporary directory) keeps the
# sweep. Times are of this machine at this moment: run the two commands alternately to compare builds.
set -euo pipefail
rgoal=${RGOAL:-target/release/rgoal}
runs=${RUNS:-100000}
steps=${STEPS:-20000}
bin=${BIN:-1000}
threads=${THREADS:-$(nproc)}
format=${FORMAT:-csv}
out=${OUT:-$(mktemp -d)/sweep}
config=$(mktemp --suffix=.toml)
trap 'rm -f "$config"' EXIT
cat >"$config" <<EOF
map = "$PWD/maps/paper-fig4.txt"
steps = $steps
bin = $bin
depth = 4
seeds = $runs
format = "$format"
EOF
rm -rf "$out"
# GNU time's %e is the wall time, %M the peak resident set in KiB.
sweep_line=$( { /usr/bin/time -f "%e %M" "$rgoal" sweep --config "$config" --out "$out" --threads "$threads" --quiet; } 2>&1 | tail -1)
read -r sweep_s sweep_kib <<<"$sweep_line"
through_line=$( { /usr/bin/time -f "%e %M" "$rgoal" throughput --map maps/paper-fig4.txt --agents "$runs" --steps "$steps" \
    --bin "$bin" --depth 4 --threads "$threads" >/dev/null; } 2>&1 | tail -1)
read -r through_s through_kib <<<"$through_line"
total=$((runs * steps))
python3 - "$runs" "$steps" "$bin" "$threads" "$total" "$sweep_s" "$sweep_kib" "$through_s" "$through_kib" "$out" <<'EOF'
import os, sys
runs, steps, bin_, threads, total = map(int, sys.argv[1:6])
sweep_s, sweep_kib, through_s, through_kib = float(sys.argv[6]), int(sys.argv[7]), float(sys.argv[8]), int(sys.argv[9])
out = sys.argv[10]
print(f"{runs:,} runs x {steps:,} real steps ({steps // bin_} windows each), {threads} threads, rows as {os.environ.get('FORMAT', 'csv')}")
print(f"| what | wall | real steps/s | peak memory |")
print(f"|---|---:|---:|---:|")
print(f"| sweep | {sweep_s:.1f} s | {total / sweep_s / 1e6:.1f} M | {sweep_kib / 1024:.0f} MiB |")
print(f"| throughput, the same runs | {through_s:.1f} s | {total / through_s / 1e6:.1f} M | {through_kib / 1024:.0f} MiB |")
print(f"sweep / throughput: {sweep_s / through_s:.2f}x the time")
for f in sorted(os.listdir(out)):
    p = os.path.join(out, f)
    if os.path.isfile(p):
        print(f"  {f}: {os.path.getsize(p) / 1e6:.1f} MB")
EOF
