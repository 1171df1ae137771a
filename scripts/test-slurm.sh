#!/usr/bin/env bash
# The Slurm flow of a real cluster, on a single-node Slurm brought up here from Debian's packages:
#  1. submit a sweep with scripts/slurm-submit.sh (2 shards of 1 CPU) under a 1-minute time limit, so that
#     Slurm cuts both shards mid-run with SIGTERM (and the merge job is dropped);
#  2. submit it again with the same arguments: every shard resumes, and the merge job follows;
#  3. check that the merged files equal an unsharded sweep of the same config byte for byte.
# About 6 minutes on 2 cores. It needs root (to install and start munge and Slurm); where the packages
# cannot be installed it says SKIPPED and why, and exits 0 (with RGOAL_REQUIRE_ALL=1, as .ci/run sets it,
# a skip is a failure: exit 1). Any other failure exits 1.
#
# The set-up, as a new user would do it: apt-get install slurm-wlm munge; a munge key; munged started by
# hand (no systemd); a slurm.conf for one node with every CPU, select/cons_tres, proctrack/linuxproc,
# task/none; slurmctld and slurmd started by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
say() { echo "test-slurm: $*"; }
skip() {
    if [ "${RGOAL_REQUIRE_ALL:-}" = 1 ]; then
        say "SKIPPED is a failure with RGOAL_REQUIRE_ALL=1: $*"
        exit 1
    fi
    say "SKIPPED: $*"
    exit 0
}

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null || skip "slurm-wlm and munge are not installed and this is not root with apt-get"
    say "installing slurm-wlm and munge from Debian's packages"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge; } >/dev/null 2>&1 \
        || skip "apt-get could not install slurm-wlm and munge"
fi
[ "$(id -u)" = 0 ] || skip "starting munged, slurmctld and slurmd needs root"

work=$(mktemp -d)
export SLURM_CONF=$work/slurm.conf
cleanup() {
    scancel --full --user root >/dev/null 2>&1 || true
    for d in slurmd slurmctld; do
        [ -f "$work/$d.pid" ] && kill "$(cat "$work/$d.pid")" 2>/dev/null || true
    done
    sleep 1
    rm -rf "$work"
}
trap cleanup EXIT

# munge: a key, and the daemon as its own user.
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge
[ -s /etc/munge/munge.key ] || mungekey --create
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
pgrep -x munged >/dev/null || su -s /bin/sh munge -c /usr/sbin/munged
munge -n | unmunge >/dev/null || { say "FAILED: munge does not work"; exit 1; }

# Slurm: one node with every CPU of this machine.
host=$(hostname -s)
mkdir -p "$work/state" "$work/spool" "$work/log"
cat > "$SLURM_CONF" <<CONF
ClusterName=rgoal-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
KillWait=30
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -qx idle && break
    sleep 1
done
sinfo -h -o %T | grep -qx idle || { say "FAILED: the node did not come up"; cat "$work/log/"*; exit 1; }
say "single-node Slurm $(slurmctld -V | cut -d' ' -f2) up on $host with $(nproc) CPUs"

cargo build --release --quiet
# Where cargo put it: under CARGO_TARGET_DIR when that is set (a CI's shared target), else target/.
export RGOAL=${CARGO_TARGET_DIR:-$PWD/target}/release/rgoal
# About 3 minutes of work per shard on one CPU here (4,000 runs of 0.04-0.05 s with the AVX-512 kernel,
# December 2026): twice the time limit (which Slurm enforces 60 to 90 s after the start), so the shards
# are cut about halfway. Fewer seeds cut too close: with 1,500 a shard could finish its last runs as the
# limit came (2,868 of 3,000 runs were done at the cut), a race the check below allows but that leaves
# nothing to resume; with 3,000, 3,891 of 6,000.
config=$work/sweep.toml
cat > "$config" <<TOML
map = "$PWD/maps/paper-fig4.txt"
steps = 3_000_000
bin = 100_000
seeds = 4000
depth = [0, 4]
TOML
out=$work/cluster

# Waits for the queue to empty. This guards against a hang, not against a slow machine: the resubmitted
# shards run about 2,000 runs of 3M steps each on one CPU, 2 minutes at 40 M steps/s but 7 to 10 minutes
# where the machine gives 8 to 11 M/s (measured on this VM, December 2026), so the bound is generous.
wait_idle() {
    for _ in $(seq 2400); do
        [ -z "$(squeue -h)" ] && return 0
        sleep 1
    done
    say "FAILED: jobs still queued after 40 minutes"; squeue; exit 1
}

say "1. submitting 2 shards under a 1-minute time limit"
RGOAL_TIME=1 scripts/slurm-submit.sh "$config" "$out" 2 1
wait_idle
cut=0
for k in 0 1; do
    grep -q "DUE TO TIME LIMIT" "$out"/logs/shard-*_"$k".log || continue
    cut=$((cut + 1))
    grep -q "SIGTERM: stopping" "$out"/logs/shard-*_"$k".log \
        || { say "FAILED: shard $k did not stop on SIGTERM"; cat "$out"/logs/*; exit 1; }
    if ! grep -q "complete = false" "$out/shard-$k/manifest.toml"; then
        # A shard whose last runs ended between the SIGTERM and its stop is complete, and right to say so:
        # then its journal holds every one of its runs.
        [ "$(wc -l < "$out/shard-$k/journal.jsonl")" = 4000 ] \
            || { say "FAILED: shard $k was cut but says it is complete"; exit 1; }
        say "   shard $k finished its last runs as the time limit came: complete, not cut"
        cut=$((cut - 1))
    fi
done
[ "$cut" -gt 0 ] || { say "FAILED: no shard was cut by its time limit (a faster machine: raise seeds)"; exit 1; }
[ ! -e "$out/merged" ] || { say "FAILED: the merge ran after a shard failed"; exit 1; }
done_first=$(cat "$out"/shard-*/journal.jsonl | wc -l)
say "   $cut of 2 shards cut by Slurm's SIGTERM at the time limit, $done_first of 8000 runs kept; no merge"

say "2. submitting again with the same arguments"
scripts/slurm-submit.sh "$config" "$out" 2 1
wait_idle
[ -f "$out/merged/manifest.toml" ] || { say "FAILED: no merge"; cat "$out"/logs/*; exit 1; }
grep -q "complete = true" "$out/merged/manifest.toml" || { say "FAILED: the merge is not complete"; exit 1; }

say "3. the same sweep on this machine alone"
"$RGOAL" sweep --config "$config" --out "$work/whole" --threads "$(nproc)" --quiet
for f in journal.jsonl runs.csv summary.csv episodes.csv status.csv; do
    cmp "$work/whole/$f" "$out/merged/$f" || { say "FAILED: $f differs from the unsharded sweep"; exit 1; }
done
say "passed: shards cut at the time limit, resubmitted and merged equal an unsharded sweep byte for byte"
