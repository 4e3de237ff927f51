#!/usr/bin/env bash
# The Slurm path end to end on one machine: starts munged, slurmctld and slurmd (Debian's munge and
# slurm-wlm, as root), submits `qnav reproduce --quick --emit slurm` as a 4-task job array, waits,
# merges, and checks that results.json is byte for byte the unsharded run's. Stops the daemons it
# started, by their pids, however it ends.
#
# Usage: scripts/slurm_check.sh QNAV UNSHARDED_DIR
#   QNAV           the qnav binary the tasks run
#   UNSHARDED_DIR  the --out of `qnav reproduce --quick` run by one process (its results.json is
#                  the reference)
set -euo pipefail
qnav="$(realpath "$1")"
whole="$(realpath "$2")"
test -s "$whole/results.json" || { echo "error: $whole/results.json is missing" >&2; exit 1; }
for cmd in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$cmd" >/dev/null || { echo "error: $cmd not found (Debian: apt-get install slurm-wlm munge)" >&2; exit 1; }
done

work="$(mktemp -d)"
pids=()
stop_daemons() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$work"
}
trap stop_daemons EXIT

# munge: the key Debian's package made (or a new one), a socket and pid file of our own.
mkdir -p /run/munge /var/lib/munge /var/log/munge
test -s /etc/munge/munge.key || mungekey --create --force
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0700 /etc/munge
munged --foreground --force --socket="$work/munge.socket" --pid-file="$work/munged.pid" \
  --log-file="$work/munged.log" >"$work/munged.out" 2>&1 &
pids+=($!)

export SLURM_CONF="$work/slurm.conf"
mkdir -p "$work/state" "$work/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=qnavcheck
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=localhost CPUs=$(nproc) RealMemory=2000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
for _ in $(seq 50); do test -S "$work/munge.socket" && break; sleep 0.1; done
slurmctld -D -i >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost >"$work/slurmd.out" 2>&1 &
pids+=($!)

idle=""
for _ in $(seq 120); do
  idle="$(sinfo -h -o %t 2>/dev/null || true)"
  [ "$idle" = "idle" ] && break
  sleep 0.5
done
if [ "$idle" != "idle" ]; then
  echo "error: the Slurm node did not come up (sinfo: '$idle')" >&2
  tail -n 20 "$work"/*.log "$work"/*.out >&2 || true
  exit 1
fi

out="$work/sharded"
"$qnav" reproduce --quick --out "$out" --emit slurm --shards 4 >/dev/null
jid="$(sbatch --parsable "$out/qnav-reproduce.sbatch")"
echo "slurm: job array $jid of 4 tasks submitted"
for _ in $(seq 3600); do
  [ -z "$(squeue -h -j "$jid" 2>/dev/null)" ] && break
  sleep 1
done
if [ -n "$(squeue -h -j "$jid" 2>/dev/null)" ]; then
  echo "error: the job array $jid did not finish within an hour" >&2; exit 1
fi
logs=("$out"/slurm/"$jid"_*.out)
test "${#logs[@]}" -eq 4 || { echo "error: expected 4 task logs, found ${#logs[@]}" >&2; exit 1; }
if grep -l "error" "${logs[@]}"; then cat "${logs[@]}" >&2; exit 1; fi
"$qnav" merge "$out"
cmp "$whole/results.json" "$out/results.json" \
  || { echo "error: the 4-shard Slurm run's results.json differs from the unsharded run's" >&2; exit 1; }
echo "slurm: 4 array tasks merged to the unsharded run's results.json, byte for byte"
