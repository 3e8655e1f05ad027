#!/usr/bin/env bash
# A real Slurm test on this one machine: installs Slurm and munge from the system packages,
# starts munged, slurmctld and slurmd, submits scripts/slurm/sweep-array.sbatch as a
# 3-task array of the smoke sweep, waits, and checks that the union of the shards equals
# a local full run (scripts/slurm/compare_union.py). Every daemon it started is stopped
# by its PID on exit. Without root, apt-get or the package registry, it says it skipped
# and exits 0; any failure after the daemons are up fails.
#
#   scripts/slurm/test_local_array.sh SWEEP_BIN PYTHON
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
sweep_bin=$(realpath "${1:?usage: $0 SWEEP_BIN PYTHON}")
python=${2:?usage: $0 SWEEP_BIN PYTHON}
tasks=3

skip() {
    echo "slurm test SKIPPED: $*"
    exit 0
}
[ "$(id -u)" = 0 ] || skip "not root (it installs packages and starts daemons as root)"
command -v apt-get > /dev/null || skip "no apt-get (not a Debian-like system)"
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null \
    || ! command -v sbatch > /dev/null || ! command -v munged > /dev/null; then
    echo "installing slurmctld slurmd slurm-client munge"
    install() {
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
            slurmctld slurmd slurm-client munge >> /tmp/quarter-sweep-slurm-apt.log 2>&1
    }
    # Package lists may be missing or stale on a fresh machine: update once and retry.
    install || { apt-get update >> /tmp/quarter-sweep-slurm-apt.log 2>&1 && install; } \
        || { tail -5 /tmp/quarter-sweep-slurm-apt.log;
             skip "apt-get install failed (no package registry?)"; }
fi

work=$(mktemp -d /var/tmp/quarter-sweep-slurm.XXXXXX)
started_pids=()
dump_logs() {
    for f in "$work"/*.log "$work"/slurm-*.out; do
        [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }
    done
}
stop_daemons() {
    local status=$?
    [ $status -ne 0 ] && dump_logs
    scancel --full --quiet --user=root 2> /dev/null || true
    for pid in "${started_pids[@]}"; do
        kill "$pid" 2> /dev/null || true
    done
    for pid in "${started_pids[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2> /dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2> /dev/null || true
    done
    rm -rf "$work"
    exit $status
}
trap stop_daemons EXIT

# munged, as user munge, with the packaged key; left alone if one already runs.
mkdir -p /run/munge /var/lib/munge /var/log/munge
chown munge:munge /run/munge /var/lib/munge /var/log/munge /etc/munge /etc/munge/munge.key
chmod 0700 /etc/munge
chmod 0400 /etc/munge/munge.key
if ! munge -n > /dev/null 2>&1; then
    rm -f /run/munge/munged.pid
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    started_pids+=("$(cat /run/munge/munged.pid)")
fi
munge -n | unmunge > /dev/null

host=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$work/slurm.conf
mkdir -p "$work/state" "$work/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=quarter-sweep-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

/usr/sbin/slurmctld -f "$SLURM_CONF"
for _ in $(seq 100); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.1; done
started_pids+=("$(cat "$work/slurmctld.pid")")
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
started_pids+=("$(cat "$work/slurmd.pid")")

state=""
for _ in $(seq 100); do
    state=$(sinfo -h -N -o %T 2> /dev/null | head -1 || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || { echo "the node did not become idle (state: ${state:-none})"; exit 1; }
echo "slurm up: node $host idle, $cpus CPUs; daemons ${started_pids[*]}"

"$sweep_bin" run sweeps/smoke.yaml --out "$work/local" --quiet
# One CPU per task: the three tasks share the two cores as a cluster's nodes would.
SWEEP=$sweep_bin timeout 600 sbatch --wait --array=1-$tasks --cpus-per-task=1 \
    --chdir="$repo" --output="$work/slurm-%A_%a.out" \
    scripts/slurm/sweep-array.sbatch sweeps/smoke.yaml "$work/array" > "$work/sbatch.txt"
cat "$work/sbatch.txt"
cat "$work"/slurm-*.out
"$python" scripts/slurm/compare_union.py "$work/local" "$work/array" "$tasks"
echo "slurm test passed: a $tasks-task array equals the local run"
