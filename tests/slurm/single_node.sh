#!/usr/bin/env bash
# Runs a campaign plan as a Slurm job array on a single-node Slurm started here, then merges
# the runs with `report`: the path docs/training.md describes for a cluster ("Campaigns on a
# scheduler"), on one machine. Not part of `.ci/run` (it installs Debian packages and starts
# daemons as root); run it by hand: `bash tests/slurm/single_node.sh [WORKDIR]`.
#
# It plans rows R0 and S0 of the smoke profile for two seeds (4 jobs), submits them with
# `sbatch --array`, waits, and checks that every job finished and that `report` records them.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
work="${1:-$(mktemp -d)}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"

if ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    apt-get install -y -q slurm-wlm munge >/dev/null
fi

host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=monodepth
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmUser=root
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
[ -s /etc/munge/munge.key ] || mungekey --create
pgrep -x munged >/dev/null || munged --force
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q -E '^(idle|mixed|allocated)' && break
    sleep 1
done
sinfo

cargo build --release --manifest-path "$repo/Cargo.toml" >/dev/null
bin="$repo/target/release"
export PATH="$bin:$PATH"
cd "$work"
# The jobs share the dataset: the first generates data/smoke-64x64-seed2021, the others wait
# for it (its lock file), as two processes on one machine do.
monodepth-repro reproduce --plan R0 S0 --profile smoke --seeds 2 > plan.txt
cat plan.txt
jobs="$(wc -l < plan.txt)"
start=$(date +%s)
job=$(sbatch --parsable --array="1-$jobs" --cpus-per-task=1 --output="$work/job-%a.log" \
    --chdir="$work" --export="ALL,PATH=$PATH" \
    --wrap 'sed -n "${SLURM_ARRAY_TASK_ID}p" plan.txt | sh')
echo "submitted job array $job ($jobs tasks)"
while squeue -h -j "$job" 2>/dev/null | grep -q .; do sleep 2; done
echo "array finished in $(( $(date +%s) - start )) s"
sacct -j "$job" -n -o JobID,State,ExitCode 2>/dev/null || true

for group in smoke smoke-seed2022; do
    for row in R0 S0; do
        test -s "runs/$group/$row/checksums.json" || { echo "missing runs/$group/$row"; cat job-*.log; exit 1; }
    done
done
monodepth-repro report --profile smoke --runs runs --results results --out report.md --figures figures
monodepth-repro report --profile smoke --seed 2022 --runs runs --results results --out report.md --figures figures
grep -c "2 of 43 rows finished" report.md | grep -q 2
echo "OK: $jobs jobs ran as a Slurm array and report recorded both seeds ($work)"
