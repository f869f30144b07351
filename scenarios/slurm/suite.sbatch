#!/usr/bin/env bash
# One shard of the scenario suite: array task K of N runs `reflex run FILES --shard K/N` into
# OUT/shards/K (submitted by scenarios/slurm/submit.sh, which sets the variables below; the
# array's indices are 1..N). Each task writes its own folder, so the tasks share nothing but
# the read-only scenario files; merge.sbatch merges the folders afterwards.
#SBATCH --job-name=reflex-suite
#SBATCH --ntasks=1
set -euo pipefail
: "${REFLEX:?set by submit.sh: the reflex binary}"
: "${REFLEX_OUT:?set by submit.sh: the output folder}"
k=${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=1-N)}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch --array=1-N)}
mapfile -t args <"$REFLEX_OUT/slurm/args"
exec "$REFLEX" run "${args[@]}" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$REFLEX_OUT/shards/$k" --progress lines
