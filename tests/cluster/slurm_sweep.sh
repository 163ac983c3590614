#!/usr/bin/env bash
# A real single-node Slurm (Debian's slurmctld, slurmd and munge) running a
# jamlab sweep as a job array: submit, cancel one running index, see it and a
# failing task reported, resubmit, see the cancelled task resume to the
# ledger a plain `jamlab run` writes (the same state hashes) and the failing
# one still failed. Everything lives in a scratch folder (its own munge key
# and socket, slurm.conf, ports 16817/16818); only the daemons this script
# started are stopped, by their pids. Needs root (slurmd).
#   tests/cluster/slurm_sweep.sh [JAMLAB]     (default build/experiments/jamlab)
set -euo pipefail
jamlab="$(realpath "${1:-build/experiments/jamlab}")"
[[ $(id -u) -eq 0 ]] || { echo "slurm_sweep.sh: needs root (slurmd)"; exit 2; }
for b in munged slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v "$b" > /dev/null || [[ -x /usr/sbin/$b ]] || { echo "slurm_sweep.sh: $b missing (scripts/install-deps.sh)"; exit 2; }
done
scratch="$(mktemp -d /tmp/jamlab-slurm.XXXXXX)"
chmod 755 "$scratch"
t0=$SECONDS
say() { printf '[%4d s] %s\n' $((SECONDS - t0)) "$*"; }
stop_daemons() {
  for f in "$scratch/slurmd.pid" "$scratch/slurmctld.pid" "$scratch/munge/munged.pid"; do
    [[ -s "$f" ]] && kill "$(cat "$f")" 2> /dev/null || true
  done
  sleep 1
  [[ -n "${KEEP:-}" ]] || rm -rf "$scratch"
}
trap stop_daemons EXIT

# 1. munge with its own key and socket.
mkdir -p "$scratch/munge"
dd if=/dev/urandom of="$scratch/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$scratch/munge"
chmod 755 "$scratch/munge"
chmod 400 "$scratch/munge/munge.key"
sock="$scratch/munge/munge.socket"
su -s /bin/sh munge -c "/usr/sbin/munged --key-file=$scratch/munge/munge.key --socket=$sock \
  --pid-file=$scratch/munge/munged.pid --log-file=$scratch/munge/munged.log --seed-file=$scratch/munge/munged.seed"
munge -n -S "$sock" | unmunge -S "$sock" | grep -q "STATUS: *Success" || { echo "munge does not work"; exit 1; }
say "munged up (pid $(cat "$scratch/munge/munged.pid"))"

# 2. slurm.conf in the scratch folder; SLURM_CONF points every client at it.
host="$(hostname -s)"
mem=$(( $(free -m | awk '/^Mem:/ {print $7}') * 8 / 10 ))
mkdir -p "$scratch/state" "$scratch/spool"
cat > "$scratch/slurm.conf" <<CONF
ClusterName=jamlab-test
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/slurmctld.log
SlurmdLogFile=$scratch/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
KillWait=5
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$scratch/slurm.conf"
/usr/sbin/slurmctld
/usr/sbin/slurmd
for _ in $(seq 60); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || { echo "the node did not come up"; cat "$scratch"/slurm*.log; exit 1; }
say "slurmctld (pid $(cat "$scratch/slurmctld.pid")) and slurmd (pid $(cat "$scratch/slurmd.pid")) up; node idle"

# 3. A sweep: two quick tasks, one long enough to cancel mid-campaign, one failing.
work="$scratch/work"
mkdir -p "$work"
cat > "$work/spec.json" <<JSON
{
  "base": {"seed": 3, "grains": {"count": 30, "radius": 0.005}, "container": {"kind": "cylinder", "radius": 0.025},
           "preparation": {"max_time": 1.0}, "campaign": {"removals": 1, "max_relax_time": 0.1},
           "measure": {"bulk_margin_diameters": 1}},
  "protocols": {"quick": {},
                "long": {"grains.count": 70, "campaign.removals": 12, "campaign.max_relax_time": 0.2},
                "broken": {"from": {"ledger": "$work/no-such-ledger", "step": 0}}},
  "seeds": [1, 2]
}
JSON
"$jamlab" sweep plan "$work/spec.json" --out "$work/s"
"$jamlab" sweep slurm "$work/s" --partition debug --time 0:10:00 --cpus 1 --max-parallel 2
job=$(sbatch --parsable "$work/s/sweep.sbatch")
say "submitted array job $job"
long=long_s1
idx=$("$jamlab" sweep status "$work/s" | awk -v id="$long" '$3 == id {print $1}')
# Cancel the long task once its ledger holds step 0 and a removal.
for _ in $(seq 600); do
  [[ -f "$work/s/tasks/$long/ledger/index.h5" ]] &&
    "$jamlab" inspect "$work/s/tasks/$long/ledger" --json 2> /dev/null |
      /usr/bin/python3 -c 'import json,sys; sys.exit(0 if len(json.load(sys.stdin)["steps"]) >= 2 else 1)' &&
    break
  sleep 0.2
done
scancel "${job}_${idx}"
say "cancelled ${job}_${idx} ($long) with $("$jamlab" inspect "$work/s/tasks/$long/ledger" --json |
  /usr/bin/python3 -c 'import json,sys; print(len(json.load(sys.stdin)["steps"]))') committed steps"
while [[ -n "$(squeue -h -j "$job" 2> /dev/null)" ]]; do sleep 1; done
say "array $job drained"
"$jamlab" sweep status "$work/s" | tee "$scratch/status1.txt"
fail() { echo "FAIL: $*"; exit 1; }
grep -q "failed   $long " "$scratch/status1.txt" || fail "$long not reported failed after scancel"
grep -q "failed   broken_s1 " "$scratch/status1.txt" || fail "broken_s1 not reported failed"
grep -q "^6 tasks: 3 done, 0 running, 3 failed, 0 pending" "$scratch/status1.txt" || fail "first status"

# 4. Resubmit: only the tasks not done; the cancelled one resumes.
"$jamlab" sweep slurm "$work/s" --partition debug --time 0:10:00 --cpus 1 --max-parallel 2
job2=$(sbatch --parsable --wait "$work/s/sweep.sbatch" || true)
say "resubmitted as $job2; drained"
"$jamlab" sweep status "$work/s" | tee "$scratch/status2.txt"
grep -q "^6 tasks: 4 done, 0 running, 2 failed, 0 pending" "$scratch/status2.txt" || fail "second status"
grep -q "resuming .*$long/ledger at step" "$work/s/slurm/${job2}_${idx}.out" || fail "$long did not resume"
grep -q '"attempts":2' "$work/s/tasks/broken_s1/status.json" || fail "broken_s1 not attempted twice"

# 5. The resumed ledger against an uninterrupted run of the same config.
"$jamlab" run "$work/s/tasks/$long/config.json" --ledger "$work/ref" -q
hashes() { "$jamlab" inspect "$1" --json | /usr/bin/python3 -c \
  'import json,sys; print(" ".join(s["state_hash"][:8] for s in json.load(sys.stdin)["steps"]))'; }
a="$(hashes "$work/ref")"
b="$(hashes "$work/s/tasks/$long/ledger")"
echo "uninterrupted: $a"
echo "resumed:       $b"
[[ "$a" == "$b" ]] || fail "the resumed ledger differs from the uninterrupted run"
say "PASS"
