#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, for running the study through Snakemake's SLURM
# executor without a real cluster (README, "On a SLURM cluster"; tests/test_slurm.py).
#
#   tools/local_slurm.sh start     install slurm-wlm and munge if missing (apt-get, as root),
#                                  write the configuration, start munged, slurmctld and slurmd,
#                                  wait until the node is idle; prints the line to source
#   tools/local_slurm.sh env       print `export SLURM_CONF=...` (optional: while the cluster
#                                  runs, /etc/slurm/slurm.conf links to its configuration)
#   tools/local_slurm.sh status    say which of the three daemons run (exit 1 if not all)
#   tools/local_slurm.sh stop      stop the daemons this script started, and nothing else
#
# Everything lives in one state folder ($SPH_SLURM_DIR, default /tmp/sph-local-slurm): the
# configuration, its own munge key and socket, the daemons' pid files, logs and spool. While
# it runs, /etc/slurm/slurm.conf is a link to that configuration, as the clients (sbatch,
# srun inside a job, squeue) look there. The daemons listen on their own ports
# ($SPH_SLURM_PORT and the next one, default 6917-6918). `start` refuses on a machine that
# has a SLURM configuration of its own; `stop` only signals a pid from the state folder
# whose command line names this configuration, and removes only its own link. `start` and
# `stop` are idempotent.
#
# Job status: there is no accounting database (accounting_storage/none), so `sacct` has
# nothing to read. The controller keeps finished jobs for MinJobAge = 3600 s, and the profile
# (profiles/slurm/config.yaml) asks the executor plugin to read job states from `squeue`
# (its documented `status_command: squeue`), which needs MinJobAge above 120 s.
# Memory is enforced without cgroups: jobacct_gather/linux samples each job every second and
# OverMemoryKill ends a job above its --mem (state OUT_OF_MEMORY); time limits end a job
# with SIGTERM, then SIGKILL after KillWait = 30 s (state TIMEOUT).
set -euo pipefail

STATE=${SPH_SLURM_DIR:-/tmp/sph-local-slurm}
PORT=${SPH_SLURM_PORT:-6917}
CONF=$STATE/slurm.conf
SYSTEM_CONF=/etc/slurm/slurm.conf   # the clients' default path: a link to $CONF while running
MUNGE_SOCKET=$STATE/munge/munge.socket
DAEMONS=(munged slurmctld slurmd)

die() { echo "local_slurm: $*" >&2; exit 1; }

signature() {   # what only our daemon's command line holds
    case $1 in
        munged) echo "$MUNGE_SOCKET" ;;
        slurmctld) echo "$CONF" ;;
        slurmd) echo "$CONF" ;;
    esac
}

pid_of() {   # the pid of one of our daemons, if it runs (empty otherwise)
    local f=$STATE/$1.pid pid
    [[ -s $f ]] || return 0
    pid=$(<"$f")
    [[ -r /proc/$pid/cmdline ]] || return 0
    if tr '\0' ' ' <"/proc/$pid/cmdline" | grep -qF -e "$(signature "$1")"; then
        echo "$pid"
    fi
}

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v munged >/dev/null || missing+=(munge)
    [[ ${#missing[@]} -eq 0 ]] && return 0
    [[ $(id -u) -eq 0 ]] || die "needs ${missing[*]} (Debian packages); run as root to install"
    echo "local_slurm: installing ${missing[*]} (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1 || {
        apt-get update -qq >/dev/null && apt-get install -y -qq "${missing[@]}" >/dev/null
    } || die "apt-get could not install ${missing[*]}"
    # the packages' own services (if the machine starts them) use the system munge socket and
    # /etc/slurm: this cluster never talks to them, and leaves them as they are
}

write_config() {
    mkdir -p "$STATE"/{munge,ctld,spool,log}
    chmod 700 "$STATE/munge"
    if [[ ! -s $STATE/munge/munge.key ]]; then
        head -c 1024 /dev/urandom >"$STATE/munge/munge.key"
        chmod 400 "$STATE/munge/munge.key"
    fi
    local host node
    host=$(hostname -s)
    # this machine's CPUs, sockets, cores, threads and memory, as slurmd itself reads them
    node=$(slurmd -C | head -1 | sed -e "s/^NodeName=[^ ]*/NodeName=$host NodeAddr=127.0.0.1/" \
                                      -e 's/ UpTime=.*//')
    cat >"$CONF.tmp" <<EOF
# written by tools/local_slurm.sh: a one-node cluster (see that script)
ClusterName=sphlocal
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=3600
KillWait=30
ReturnToService=2
SlurmdTimeout=300
$node State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    mv "$CONF.tmp" "$CONF"
}

wait_for() {   # wait_for SECONDS DESCRIPTION COMMAND...: poll until COMMAND succeeds
    local limit=$1 what=$2 t0=$SECONDS
    shift 2
    until "$@" >/dev/null 2>&1; do
        (( SECONDS - t0 < limit )) || die "$what: not reached within $limit s (logs: $STATE/log)"
        sleep 0.5
    done
}

node_idle() { [[ $(SLURM_CONF=$CONF sinfo -h -N -o %t 2>/dev/null) == idle ]]; }

start() {
    install_packages
    if [[ -n $(pid_of munged) && -n $(pid_of slurmctld) && -n $(pid_of slurmd) ]]; then
        echo "local_slurm: already running ($STATE)"
        node_idle || wait_for 60 "node idle" node_idle
        env_line
        return 0
    fi
    stop_daemons quiet
    if [[ -e $SYSTEM_CONF || -L $SYSTEM_CONF ]] && ! ours_linked; then
        die "this machine has a SLURM configuration of its own ($SYSTEM_CONF): not starting"
    fi
    for p in "$PORT" "$((PORT + 1))"; do
        if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
            die "port $p is taken by another program: set SPH_SLURM_PORT"
        fi
    done
    write_config
    # where every SLURM client looks, inside a job too (the executor's job step drops
    # SLURM_CONF from a job's environment): a link to ours, removed again by `stop`
    mkdir -p "$(dirname "$SYSTEM_CONF")"
    ln -sfn "$CONF" "$SYSTEM_CONF"
    munged --key-file="$STATE/munge/munge.key" --socket="$MUNGE_SOCKET" \
           --pid-file="$STATE/munged.pid" --log-file="$STATE/log/munged.log" \
           --seed-file="$STATE/munge/munge.seed" --force
    wait_for 20 "munged" test -S "$MUNGE_SOCKET"
    slurmctld -f "$CONF"
    wait_for 60 "slurmctld" env SLURM_CONF="$CONF" scontrol ping
    slurmd -f "$CONF"
    wait_for 90 "node idle" node_idle
    echo "local_slurm: started ($(SLURM_CONF=$CONF sinfo -h -N -o '%N: %c CPUs, %m MB, %t'))"
    env_line
}

stop_daemons() {
    local d pid
    for d in slurmd slurmctld munged; do
        pid=$(pid_of "$d")
        [[ -n $pid ]] || continue
        kill "$pid" 2>/dev/null || true
        wait_for 30 "$d to stop" bash -c "! kill -0 $pid"
        [[ ${1:-} == quiet ]] || echo "local_slurm: stopped $d ($pid)"
    done
}

ours_linked() { [[ -L $SYSTEM_CONF && $(readlink "$SYSTEM_CONF") == "$CONF" ]]; }

stop() {
    [[ -d $STATE ]] || { echo "local_slurm: not started here ($STATE)"; return 0; }
    # jobs still running are ended with the daemons (their state folder is kept)
    stop_daemons
    if ours_linked; then rm -f "$SYSTEM_CONF"; fi
}

status() {
    local d pid ok=0
    for d in "${DAEMONS[@]}"; do
        pid=$(pid_of "$d")
        if [[ -n $pid ]]; then echo "$d: running ($pid)"; else echo "$d: not running"; ok=1; fi
    done
    [[ $ok -eq 0 ]] && SLURM_CONF=$CONF sinfo -N -o '%N %c %m %t' 2>/dev/null | sed 's/^/  /'
    return $ok
}

env_line() { echo "export SLURM_CONF=$CONF"; }

case ${1:-} in
    start) start ;;
    stop) stop ;;
    status) status ;;
    env) env_line ;;
    *) echo "usage: $0 start|stop|status|env" >&2; exit 2 ;;
esac
