#!/usr/bin/env bash
# A campaign on a Slurm cluster: N shards as an array job, then one merge
# job that starts when every shard has succeeded.  Submit from a checkout
# with `lpvev` on PATH and the design written (lpvev design ... -o design.json):
#
#   N=8 examples/cluster/slurm_campaign.sh
#
# The merged folder run_campaign/ is the one `lpvev campaign SPEC -o
# run_campaign` writes on one machine (same results, summary and figure).
set -euo pipefail

N=${N:-8}
SPEC=${SPEC:-examples/campaign.toml}
DESIGN=${DESIGN:-design.json}
OUT=${OUT:-run_campaign}
mkdir -p shards logs

shards=$(sbatch --parsable --array=1-"$N" --cpus-per-task=4 --time=01:00:00 \
    --job-name=lpvev-shard --output=logs/shard-%a.out --wrap \
    "RAYON_NUM_THREADS=\$SLURM_CPUS_PER_TASK lpvev campaign $SPEC --design $DESIGN \
     --shard \$SLURM_ARRAY_TASK_ID/$N -o shards/\$SLURM_ARRAY_TASK_ID --quiet")

sbatch --dependency=afterok:"$shards" --job-name=lpvev-merge \
    --output=logs/merge.out --wrap \
    "lpvev campaign merge shards/* -o $OUT"
