#!/usr/bin/env bash
# The merge after the array (submitted by scenarios/slurm/submit.sh with
# --dependency=afterok:ARRAY): `reflex report OUT/shards/* --out OUT` writes OUT/summary.md and
# OUT/report.html (and the sweep plots and the paper's figures) from every shard's run folders.
#SBATCH --job-name=reflex-merge
#SBATCH --ntasks=1
set -euo pipefail
: "${REFLEX:?set by submit.sh: the reflex binary}"
: "${REFLEX_OUT:?set by submit.sh: the output folder}"
mapfile -t report_args <"$REFLEX_OUT/slurm/report_args"
shards=()
for dir in "$REFLEX_OUT"/shards/*/; do shards+=("${dir%/}"); done
exec "$REFLEX" report "${shards[@]}" --out "$REFLEX_OUT" "${report_args[@]}"
