#!/usr/bin/env bash
#SBATCH --job-name=hyrecro-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hyrecro-sweep-%A_%a.out
# One task of a job array over the shards of a sweep: task K of N computes
# `hyrecro sweep ... --shard K/N` into OUT/shards/shard-K-of-N.json.
#
#   jobid=$(sbatch --parsable --array=0-3 examples/slurm/sweep.sbatch OUT SWEEP-ARGS...)
#   sbatch --dependency=afterok:$jobid examples/slurm/merge.sbatch OUT
#
# SWEEP-ARGS are those of `hyrecro sweep` without --shard and --out, e.g.
#   --example 1 --vary geometry.t=12:20:9 --vary limits.phi_max_deg=60:90:7
# HYRECRO names the binary (default: hyrecro on PATH); on a cluster, point it
# at a build on the shared file system. Every task sees the whole sweep and
# computes the designs k with k mod N = K, with the single run's seeds.
#
# N is the array's task count, or HYRECRO_SHARDS when set: re-running some
# shards of an N-shard sweep is an array of fewer tasks. `hyrecro merge`
# prints that line when shards are missing (a task failed or was cancelled):
#   sbatch --array=2,5 --export=ALL,HYRECRO_SHARDS=32 examples/slurm/sweep.sbatch OUT SWEEP-ARGS...
set -euo pipefail
out=${1:?usage: sweep.sbatch OUT SWEEP-ARGS...}
shift
n=${HYRECRO_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?submit as a job array: sbatch --array=0-(N-1) ...}}
k=${SLURM_ARRAY_TASK_ID:?submit as a job array}
mkdir -p "$out/shards"
exec "${HYRECRO:-hyrecro}" sweep "$@" --shard "$k/$n" --out "$out/shards" --quiet
