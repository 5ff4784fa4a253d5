#!/usr/bin/env bash
#SBATCH --job-name=hyrecro-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hyrecro-merge-%j.out
# The merge job of a sharded sweep: run it after the array succeeded,
#   sbatch --dependency=afterok:$jobid examples/slurm/merge.sbatch OUT
# It assembles every OUT/shards/shard-*-of-*.json into OUT/merged/sweep.parquet,
# OUT/merged/sweep.csv and OUT/merged/sweep.rrd, refusing unsound, missing or
# duplicated shards and shards of another sweep (writing nothing); for missing
# shards its log names them and gives the `sbatch --array=...` line that
# re-runs just those.
set -euo pipefail
out=${1:?usage: merge.sbatch OUT}
exec "${HYRECRO:-hyrecro}" merge "$out/merged" "$out/shards" --quiet
