#!/usr/bin/env bash
# The lane-width table of docs/performance.md: real steps per second of rgoal's kernel on its widest lanes,
# on AVX2 where the processor has it, and on the portable ones (RGOAL_LANES=portable), for S = 0, 4 and 100 and thought-mode (S = 100,
# P = 2000, T = 100), on 1 and 2 threads, each build alternated with the others in every round (this
# machine's speed drifts from minute to minute, so only ratios within a round mean much).
#
#   scripts/bench-lanes.sh                      # rgoal's two widths, 3 rounds
#   ROUNDS=5 OTHER="old=/path/to/rgoal" PROTOTYPE=/path/to/fastkernel scripts/bench-lanes.sh
#
# OTHER adds another rgoal binary (LABEL=PATH, e.g. an older commit's build); PROTOTYPE a speed-of-light
# prototype taking `--map --depth --pretrain --think --steps --seed --agents --threads` and printing
# `steps_per_second=`. Prints one line per measurement (setting, threads, build, M steps/s), then the
# lowest and highest per cell.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
rgoal=target/release/rgoal
map=maps/paper-fig4.txt
rounds=${ROUNDS:-3}
builds=("widest=$rgoal throughput --json")
# AVX2 on a machine that has AVX-512 stands in for an AVX2-only machine.
if RGOAL_LANES=avx2 "$rgoal" maze --map "$map" >/dev/null 2>&1; then
    builds+=("avx2=env RGOAL_LANES=avx2 $rgoal throughput --json")
fi
builds+=("portable=env RGOAL_LANES=portable $rgoal throughput --json")
if [ -n "${OTHER:-}" ]; then builds+=("${OTHER%%=*}=${OTHER#*=} throughput --json"); fi
if [ -n "${PROTOTYPE:-}" ]; then builds+=("prototype=$PROTOTYPE --seed 1"); fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$rounds"); do
    for setting in "S=0:--depth 0" "S=4:--depth 4" "S=100:--depth 100" "T=100:--depth 100 --pretrain 2000 --think 100"; do
        name=${setting%%:*}
        read -r -a flags <<<"${setting#*:}"
        for threads in 1 2; do
            if [ "$name" = "T=100" ]; then agents=$((2 * threads)); else agents=$((6 * threads)); fi
            for b in "${builds[@]}"; do
                label=${b%%=*}
                read -r -a cmd <<<"${b#*=}"
                text=$("${cmd[@]}" --map "$map" "${flags[@]}" --steps 3000000 --agents "$agents" --threads "$threads" 2>&1)
                rate=$(grep -oE '(steps_per_second=|"steps_per_second":)[0-9.e+]+' <<<"$text" | head -1 | grep -oE '[0-9.]+(e\+?[0-9]+)?$')
                line=$(awk -v n="$name" -v t="$threads" -v l="$label" -v v="$rate" 'BEGIN { printf "%s %s %s %.2f\n", n, t, l, v / 1e6 }')
                echo "$line" | tee -a "$out"
            done
        done
    done
done
echo "setting threads build: lowest-highest M real steps/s over $rounds rounds"
sort -k1,1 -k2,2n -k3,3 "$out" | awk '
    { key = $1 " " $2 " " $3; if (!(key in lo) || $4 < lo[key]) lo[key] = $4; if (!(key in hi) || $4 > hi[key]) hi[key] = $4; if (!(key in seen)) { order[++n] = key; seen[key] = 1 } }
    END { for (i = 1; i <= n; i++) printf "%s: %.1f-%.1f\n", order[i], lo[order[i]], hi[order[i]] }'
