#!/usr/bin/env bash
# A real single-node Slurm on this machine runs a 4-shard job array of a
# small sweep; the shards are merged and compared byte for byte with the
# same sweep run whole (docs/sweep.md).
#
#   scripts/slurm_sweep_test.sh            # as root, on a Debian machine
#
# Installs slurm-wlm and munge (Debian) if missing, writes a slurm.conf for
# this host under a scratch directory, starts munged, slurmctld and slurmd,
# submits `sbatch --array=0-3`, waits for it, runs `jcservo sweep merge`,
# and stops the daemons again. Not part of scripts/test.sh: bringing Slurm
# up and down costs more of CI's budget than the byte comparison is worth
# next to gen/tests/sweep_cli.rs, which merges --shard and SLURM_ARRAY_*
# shards the same way without the scheduler.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "== installing slurm-wlm munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
# the test profile's binary: scripts/test.sh has built its dependencies already
cargo build --profile test --quiet --bin jcservo
bin=$root/target/debug/jcservo

work=$(mktemp -d /tmp/jcservo-slurm.XXXXXX)
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work"/{spool,state,log}
cat >"$work/slurm.conf" <<EOF
ClusterName=jcservo
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf

cleanup() {
    [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
    [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
    [ -n "${munge_pid:-}" ] && kill "$munge_pid" 2>/dev/null || true
}
trap cleanup EXIT

# munge: a key of our own, a socket of our own
mkdir -p "$work/munge"
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" status=none
chmod 400 "$work/munge/munge.key"
mkdir -p /run/munge
munged --key-file="$work/munge/munge.key" --socket=/run/munge/munge.socket.2 \
    --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
    --seed-file="$work/munge/munge.seed" -f
munge_pid=$(cat "$work/munge/munged.pid")
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 1
done
sinfo

cd "$work"
cp "$root/docs/sweeps/slurm_test.toml" sweep.toml
sbatch --wait --array=0-3 --output="$work/log/shard-%a.out" --wrap \
    "$bin sweep sweep.toml --jobs 1 --out shard-\$SLURM_ARRAY_TASK_ID"
"$bin" sweep merge shard-0 shard-1 shard-2 shard-3 --out merged
"$bin" sweep sweep.toml --jobs "$cpus" --out whole
diff -r merged whole
echo "== Slurm array of 4 shards merged: byte-identical to the whole sweep ($(ls whole | wc -l) files, $(($(wc -l <whole/results.csv) - 1)) runs)"
