#!/usr/bin/env bash
#SBATCH --job-name=hyrecro-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hyrecro-merge-%j.out
# The merge job of a sharded sweep: run it after the array succeeded,
#   sbatch --dependency=afterok:$jobid examples/slurm/merge.sbatch OUT
# It assembles OUT/shards/shard-*.json into OUT/merged/sweep.parquet,
# OUT/merged/sweep.csv and OUT/merged/sweep.rrd (refusing missing or duplicated shards and shards of
# another sweep).
set -euo pipefail
out=${1:?usage: merge.sbatch OUT}
exec "${HYRECRO:-hyrecro}" merge "$out/merged" "$out"/shards/shard-*-of-*.json --quiet
