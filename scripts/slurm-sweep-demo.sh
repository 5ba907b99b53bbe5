#!/usr/bin/env bash
# Prove the SLURM recipe of docs/sweeps.md on this machine: set up a
# one-node SLURM cluster on localhost from Debian's packages, run a 4-shard
# sweep as a job array (docs/examples/sweep-array.sbatch), merge the shards
# with a dependent job (docs/examples/sweep-merge.sbatch), check that every
# grid point has exactly one row, then damage a shard, watch the merge
# refuse it, rerun that one array task and merge again.
#
# Run as root on a Debian machine that is not part of a real SLURM cluster
# (it writes /etc/slurm/slurm.conf and starts munged, slurmctld and slurmd
# directly, without systemd). CI does not run it.
#
#   cargo build --release -p boxfish   # or any built boxfish
#   sudo scripts/slurm-sweep-demo.sh
#
# Environment:
#   BOXFISH   the boxfish binary (default: target/release/boxfish of this repo)
#   WORK      the folder to run the sweep in (default: a new one under /tmp)
#   KEEP_SLURM=1  leave the daemons running at the end
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
EXAMPLES=$REPO/docs/examples
BOXFISH=${BOXFISH:-target/release/boxfish}
case $BOXFISH in
    /*) ;;
    *) BOXFISH=$REPO/$BOXFISH ;;
esac
SHARDS=4
CONF=/etc/slurm/slurm.conf
MARK="# written by boxfish scripts/slurm-sweep-demo.sh"

step() { printf '\n==> %s\n' "$*"; }
die() { printf 'slurm-sweep-demo: %s\n' "$*" >&2; exit 1; }

[[ $(id -u) -eq 0 ]] || die "run me as root (I install packages and start the SLURM daemons)"
[[ -x $BOXFISH ]] || die "no boxfish binary at $BOXFISH (build one, or set BOXFISH)"
for f in sweep-array.sbatch sweep-merge.sbatch; do
    [[ -f $EXAMPLES/$f ]] || die "missing $EXAMPLES/$f"
done

step "boxfish: $BOXFISH"
"$BOXFISH" --version || true

# ------------------------------------------------------------------ install
step "packages"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends slurm-wlm munge
fi
dpkg-query -W -f '${Package} ${Version}\n' slurm-wlm slurmctld slurmd slurm-client munge

# ------------------------------------------------------------------ munge
step "munge"
install -d -o munge -g munge -m 0700 /etc/munge
if [[ ! -s /etc/munge/munge.key ]]; then
    mungekey --create --keyfile /etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 20); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.5
    done
fi
munge -n | unmunge | grep -E '^(STATUS|UID):'

# ------------------------------------------------------------------ slurm.conf
step "slurm.conf ($CONF)"
if [[ -f $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; this machine may belong to a real cluster, so I leave it alone"
fi
# The node as slurmd sees it (CPUs, sockets, cores, threads, memory), so
# that slurmctld does not drain it for claiming more than it has.
hw=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]* //')
[[ $hw == *CPUs=* && $hw == *RealMemory=* ]] || die "unexpected output of slurmd -C: $hw"
install -d -m 0755 /etc/slurm
cat >"$CONF" <<EOF
$MARK
ClusterName=boxfish-demo
SlurmctldHost=localhost
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups: plain process tracking, no task containment.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
# Keep finished jobs visible to scontrol for 10 minutes (there is no sacct).
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
cat "$CONF"

# ------------------------------------------------------------------ daemons
step "slurmctld and slurmd"
install -d -o slurm -g slurm -m 0755 /var/spool/slurmctld /var/log/slurm
install -d -o root -g root -m 0755 /var/spool/slurmd
# Restart whatever an earlier run of this script left, so that the
# configuration just written is the one in force.
for daemon in slurmd slurmctld; do
    pidfile=/run/$daemon.pid
    pid=$(cat "$pidfile" 2>/dev/null || true)
    if [[ -n $pid && $(cat "/proc/$pid/comm" 2>/dev/null) == "$daemon" ]]; then
        echo "stopping the $daemon left running before (pid $pid)"
        kill "$pid"
        for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    fi
done
/usr/sbin/slurmctld
/usr/sbin/slurmd -N localhost

state=""
for _ in $(seq 60); do
    state=$(sinfo -h -n localhost -o '%T' 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 1
done
sinfo
[[ $state == idle ]] || {
    tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
    die "the node is '$state', not idle, after 60 s"
}

# ------------------------------------------------------------------ helpers
# Wait until none of the given jobs is queued or running.
wait_jobs() {
    local waited=0
    while [[ -n $(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null) ]]; do
        if (( waited % 10 == 0 )); then
            squeue -j "$(IFS=,; echo "$*")" -o '%.18i %.14j %.9T %.10M %R' || true
        fi
        (( waited += 2 ))
        (( waited <= 1800 )) || die "jobs $* still queued after 30 min"
        sleep 2
    done
}

# One line per job or array task: id, task, name, state, exit code.
show_jobs() {
    scontrol -o show job "$1" | awk '{
        out = ""
        for (i = 1; i <= NF; i++)
            if ($i ~ /^(JobId|ArrayTaskId|JobName|JobState|ExitCode)=/) out = out " " $i
        print substr(out, 2)
    }'
}

# Fail unless every task of each given job COMPLETED.
all_completed() {
    local j bad=""
    for j in "$@"; do
        bad+=$(scontrol -o show job "$j" | grep -v 'JobState=COMPLETED' || true)
    done
    [[ -z $bad ]] || die "a job did not complete: $bad"
}

# The merged CSV has the header and each (f, K_T) of the grid exactly once.
check_merged() {
    awk -F, -v want_f="0.5 1.0 1.5 2.0 2.5 3.0" -v want_k="10 20 30" '
        NR == 1 {
            if ($1 != "f" || $2 != "K_T") { print "bad header: " $0; bad = 1 }
            for (i = 1; i <= NF; i++) if ($i == "status") st = i
            next
        }
        {
            rows++
            seen[$1 "," $2]++
            if (st) status[$st]++
        }
        END {
            nf = split(want_f, F, " "); nk = split(want_k, K, " ")
            for (i = 1; i <= nf; i++) for (j = 1; j <= nk; j++) {
                p = F[i] "," K[j]; want[p] = 1
                if (seen[p] != 1) { printf "point %s: %d rows\n", p, seen[p]; bad = 1 }
            }
            for (p in seen) if (!(p in want)) { printf "point %s is not on the grid\n", p; bad = 1 }
            if (rows != nf * nk) { printf "%d data rows, expected %d\n", rows, nf * nk; bad = 1 }
            printf "%d data rows after the header; status:", rows
            for (s in status) printf " %s=%d", s, status[s]
            printf "\n"
            if (bad) { print "CHECK FAILED"; exit 1 }
            printf "CHECK OK: every one of the %d (f, K_T) points exactly once\n", nf * nk
        }' "$1"
}

# ------------------------------------------------------------------ the sweep
WORK=${WORK:-$(mktemp -d /tmp/boxfish-slurm-demo.XXXXXX)}
mkdir -p "$WORK"
cd "$WORK"
cp "$EXAMPLES/sweep-array.sbatch" "$EXAMPLES/sweep-merge.sbatch" .
export BOXFISH SHARDS
step "submit the $SHARDS-shard array and the dependent merge (in $WORK)"
array=$(sbatch --parsable --array=1-$SHARDS sweep-array.sbatch)
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" sweep-merge.sbatch)
merge=${merge%%;*}
echo "array job $array, merge job $merge (afterok:$array)"
squeue -o '%.18i %.14j %.9T %.10M %R'

step "wait for the jobs to leave the queue"
wait_jobs "$array" "$merge"

step "how the jobs ended"
show_jobs "$array"
show_jobs "$merge"
for ((i = 1; i <= SHARDS; i++)); do
    echo "--- slurm-sweep-${array}_${i}.out"
    cat "slurm-sweep-${array}_${i}.out"
done
echo "--- slurm-merge-${merge}.out"
cat "slurm-merge-${merge}.out"
all_completed "$array" "$merge"

step "shards"
wc -l shards/*.csv
step "check sweep.csv"
head -n 3 sweep.csv
check_merged sweep.csv
ls sweep.csv sweep.sweep.toml

# ------------------------------------------------- a lost row, and the rerun
step "lose shard 2's last row (as if its task had been killed), merge again"
cp shards/shard-2.csv shard-2.before.csv
sed -i '$ d' shards/shard-2.csv
wc -l shards/shard-2.csv
if "$BOXFISH" sweep merge shards/shard-{1..4}.csv --out sweep-damaged.csv; then
    die "sweep merge accepted a shard with a missing row"
fi
echo "(sweep merge refused, as it should)"

step "resubmit array task 2 only, then the merge"
rm -f sweep.csv sweep.sweep.toml
rerun=$(sbatch --parsable --array=2 sweep-array.sbatch)
rerun=${rerun%%;*}
merge2=$(sbatch --parsable --dependency=afterok:"$rerun" sweep-merge.sbatch)
merge2=${merge2%%;*}
echo "array job $rerun (task 2), merge job $merge2 (afterok:$rerun)"
wait_jobs "$rerun" "$merge2"
show_jobs "$rerun"
show_jobs "$merge2"
echo "--- slurm-sweep-${rerun}_2.out"
cat "slurm-sweep-${rerun}_2.out"
echo "--- slurm-merge-${merge2}.out"
cat "slurm-merge-${merge2}.out"
all_completed "$rerun" "$merge2"
check_merged sweep.csv

# ------------------------------------------------------------------ stop
if [[ ${KEEP_SLURM:-0} == 1 ]]; then
    step "leaving munged, slurmctld and slurmd running (KEEP_SLURM=1)"
else
    step "stop slurmctld and slurmd"
    scontrol shutdown
    for pidfile in /run/slurmctld.pid /run/slurmd.pid; do
        for _ in $(seq 40); do
            if [[ -s $pidfile ]] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
                sleep 0.25
            else
                break
            fi
        done
        # The daemons leave their pid files behind, and a stale
        # /run/slurmctld.pid makes `apt-get remove slurmctld` fail.
        if [[ -s $pidfile ]] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
            echo "$pidfile: still running" >&2
        else
            rm -f "$pidfile"
        fi
    done
    echo "stopped (munged is left running)"
fi
step "done: the sweep is in $WORK/sweep.csv"
