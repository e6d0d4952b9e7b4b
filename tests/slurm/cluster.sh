#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on 127.0.0.1 for the tests: munged, slurmctld and
# slurmd as the current user (root), without systemd or cgroups, everything under BASE.
#   tests/slurm/cluster.sh up BASE     starts it (about a second); prints the SLURM_CONF to export
#   tests/slurm/cluster.sh down BASE   stops each daemon by its PID (TERM, then KILL after 10 s)
# BASE must be short (a unix socket path holds at most 108 bytes): mktemp -d -t slurm.XXXX.
# Ports: CTLD_PORT (default 16817) and SLURMD_PORT (16818), clear of a system Slurm's.
# Needs slurm-wlm and munge (pipeline/setup.sh installs them). docs/cluster.md.
set -euo pipefail
action=${1:?usage: cluster.sh up|down BASE}
base=${2:?usage: cluster.sh up|down BASE}
node=node1
ctld_port=${CTLD_PORT:-16817}
slurmd_port=${SLURMD_PORT:-16818}

stop() {  # stop the daemons named, by the PIDs their files hold
  local pids=() d
  for d in "$@"; do [ -f "$base/$d.pid" ] && pids+=("$(cat "$base/$d.pid")"); done
  [ ${#pids[@]} -eq 0 ] && return 0
  kill -TERM "${pids[@]}" 2>/dev/null || true
  for _ in $(seq 200); do kill -0 "${pids[@]}" 2>/dev/null || break; sleep 0.05; done
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null; done
  for d in "$@"; do rm -f "$base/$d.pid"; done
}

if [ "$action" = down ]; then
  stop slurmd slurmctld
  stop munged
  exit 0
fi
[ "$action" = up ] || { echo "cluster.sh: expected up or down, got '$action'" >&2; exit 2; }
for tool in munged mungekey munge slurmctld slurmd scontrol sinfo sbatch squeue scancel; do
  command -v "$tool" >/dev/null ||
    { echo "cluster.sh: '$tool' is not installed (slurm-wlm and munge: pipeline/setup.sh)" >&2; exit 1; }
done
mkdir -p "$base"/{munge,state,spool/$node,log,etc}
chmod 0755 "$base" "$base/munge"  # munged needs its socket's folders open to all (execute)
fail() {  # a daemon that did not come up: its log, then everything stopped
  echo "cluster.sh: $1" >&2
  for f in "$base"/log/*; do echo "--- $f" >&2; tail -n 20 "$f" >&2; done
  stop slurmd slurmctld
  stop munged
  exit 1
}

# munge: a key of our own and a private socket (every daemon's output to files: a daemon
# holding the caller's stdout would keep a pipe reading it open for ever)
mungekey --create --keyfile="$base/munge/munge.key" --bits=1024 > "$base/log/mungekey.out" 2>&1
chmod 0400 "$base/munge/munge.key"
munged --foreground --key-file="$base/munge/munge.key" --socket="$base/munge/munge.socket.2" \
  --pid-file="$base/munge/munged.pid" --log-file="$base/log/munged.log" --seed-file="$base/munge/munged.seed" \
  > "$base/log/munged.out" 2>&1 < /dev/null &
echo $! > "$base/munged.pid"
for _ in $(seq 100); do [ -S "$base/munge/munge.socket.2" ] && break; sleep 0.05; done
munge -n -S "$base/munge/munge.socket.2" 2>/dev/null | unmunge -S "$base/munge/munge.socket.2" > /dev/null 2>&1 ||
  fail "munged did not answer on $base/munge/munge.socket.2"

cpus=$(nproc)
cat > "$base/etc/slurm.conf" <<CONF
ClusterName=drapetest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$base/munge/munge.socket.2
StateSaveLocation=$base/state
SlurmdSpoolDir=$base/spool/%n
SlurmctldPidFile=$base/slurmctld.pidfile
SlurmdPidFile=$base/slurmd.pidfile
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$base/log/jobcomp.txt
MpiDefault=none
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0
DependencyParameters=kill_invalid_depend
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MaxArraySize=10001
MinJobAge=10
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF="$base/etc/slurm.conf"

slurmctld -D -c -i -f "$SLURM_CONF" > "$base/log/slurmctld.out" 2>&1 < /dev/null &
echo $! > "$base/slurmctld.pid"
for _ in $(seq 200); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.05; done
scontrol ping 2>/dev/null | grep -q UP || fail "slurmctld did not answer scontrol ping"

slurmd -D -N "$node" -f "$SLURM_CONF" > "$base/log/slurmd.out" 2>&1 < /dev/null &
echo $! > "$base/slurmd.pid"
for _ in $(seq 400); do
  case "$(sinfo -h -N -o '%t' 2>/dev/null || true)" in idle*) break ;; esac
  sleep 0.05
done
case "$(sinfo -h -N -o '%t' 2>/dev/null || true)" in
  idle*) ;;
  *) fail "slurmd did not register (node state: '$(sinfo -h -N -o '%t' 2>/dev/null || true)')" ;;
esac
echo "$SLURM_CONF"
