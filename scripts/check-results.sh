#!/usr/bin/env bash
# The oracle: checks the output of a fresh `rgoal reproduce --all --out DIR` against the committed
# results/. Every committed CSV and PNG must be byte-identical; each sweep's runs.csv, which is not
# committed (it is made from the sweep's journal on demand), must have the length and xxh3 checksum that
# the committed manifest lists for it. The manifests themselves differ (their command, commit and times
# are the fresh run's), and so does report.html (it names DIR).
#
#   target/release/rgoal reproduce --all --out /tmp/fresh && scripts/check-results.sh /tmp/fresh
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/check-results.sh DIR, where DIR is the --out of a fresh rgoal reproduce --all}
failed=0
checked=0
while IFS= read -r file; do
    rel=${file#results/}
    if ! cmp -s "$file" "$out/$rel"; then
        echo "differs: $rel" >&2
        failed=1
    fi
    checked=$((checked + 1))
done < <(git ls-files 'results/*.csv' 'results/*.png')
# The [files."runs.csv"] entry of a manifest: its byte count and checksum.
runs_entry() { awk '/^\[files\."runs\.csv"\]$/ { on = 1; next } on && /^$/ { exit } on' "$1"; }
while IFS= read -r manifest; do
    rel=${manifest#results/}
    want=$(runs_entry "$manifest")
    [ -n "$want" ] || continue
    got=$(runs_entry "$out/$rel" 2>/dev/null || true)
    if [ "$want" != "$got" ]; then
        echo "differs: ${rel%manifest.toml}runs.csv (committed manifest: $(echo $want); fresh: $(echo $got))" >&2
        failed=1
    fi
    checked=$((checked + 1))
done < <(git ls-files 'results/*manifest.toml')
if [ "$failed" = 0 ]; then
    echo "results: all $checked files agree with $out"
fi
exit "$failed"
