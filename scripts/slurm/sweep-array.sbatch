#!/bin/bash
# Runs one quarter-sweep spec as a Slurm job array: task i of an N-task array runs shard
# i/N of the plan (consecutive runs of about 1/N of the cost) and writes
# OUT/results-shard-K-of-N.parquet. Together the N files are the whole sweep, read as one
# table from OUT (e.g. polars.read_parquet("OUT/results*.parquet")).
#
# Usage (the array must be contiguous; its size is the number of shards):
#   sbatch --array=1-16 scripts/slurm/sweep-array.sbatch SPEC [OUT]
#   sbatch --array=0-2 --cpus-per-task=8 scripts/slurm/sweep-array.sbatch sweeps/paper.yaml out/paper
#
# OUT defaults to out/<spec file name without .yaml>; it must be on a file system every
# node sees. Every task runs with --resume, so a task that was pre-empted, requeued or
# resubmitted continues from its last checkpoint instead of starting again, and a task
# whose shard is already complete does nothing. Set SWEEP to the binary to use (default:
# `sweep` on PATH, else ./target/release/sweep).
#
#SBATCH --job-name=quarter-sweep
#SBATCH --output=slurm-%A_%a.out
#SBATCH --requeue
#SBATCH --signal=B:TERM@60

set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: sbatch --array=1-N $0 SPEC [OUT]" >&2
    exit 2
fi
spec=$1
out=${2:-out/$(basename "${spec%.*}")}

: "${SLURM_ARRAY_TASK_ID:?not in a job array: submit with sbatch --array=1-N}"
min=${SLURM_ARRAY_TASK_MIN:?}
max=${SLURM_ARRAY_TASK_MAX:?}
count=${SLURM_ARRAY_TASK_COUNT:-$((max - min + 1))}
if [ $((max - min + 1)) -ne "$count" ]; then
    echo "the array $min-$max has $count tasks: it must be contiguous (no step, no list)" >&2
    exit 2
fi
k=$((SLURM_ARRAY_TASK_ID - min + 1))
n=$count

sweep_bin=${SWEEP:-}
if [ -z "$sweep_bin" ]; then
    if command -v sweep > /dev/null; then
        sweep_bin=sweep
    else
        sweep_bin=./target/release/sweep
    fi
fi

threads=${SLURM_CPUS_PER_TASK:-0}
echo "quarter-sweep: task $SLURM_ARRAY_TASK_ID = shard $k/$n of $spec into $out ($threads threads, 0 = all)"
# exec: the TERM Slurm sends before pre-emption reaches sweep, which seals its finished
# runs and exits; the requeued task resumes from them.
exec "$sweep_bin" run "$spec" --out "$out" --shard "$k/$n" --threads "$threads" --resume --quiet
