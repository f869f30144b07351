#!/usr/bin/env bash
# Submits the scenario suite to Slurm as a job array of N shards and a dependent merge job:
#
#   scenarios/slurm/submit.sh [--shards N] [--out DIR] [--reflex BIN] [--sbatch "ARGS"]
#                             [-- FILE... [reflex run flags]]
#
#   --shards N    array tasks (default 4); task K runs `reflex run FILES --shard K/N`
#   --out DIR     output folder, on a file system every node sees (default: out); the shards
#                 write DIR/shards/K, the merge writes DIR/summary.md and DIR/report.html
#   --reflex BIN  the reflex binary (default: build/scenarios/reflex), on that file system too
#   --sbatch ARGS extra sbatch options for every job, e.g. "--partition=short --time=30"
#   FILE...       scenario files (default: scenarios/*.yaml, sorted); flags such as --no-images
#                 go to every shard (--no-images and --no-plots also to the merge)
#
# Prints "array job: ID" and "merge job: ID". The merge runs only if every shard succeeds
# (--dependency=afterok): a shard with a FAILED run exits 1 and holds it; its folder is written,
# so `reflex report DIR/shards/* --out DIR` merges by hand.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
shards=4
out=out
reflex=build/scenarios/reflex
extra=()
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --reflex) reflex=$2; shift 2 ;;
    --sbatch) read -r -a extra <<<"$2"; shift 2 ;;
    --) shift; args=("$@"); break ;;
    *) echo "submit.sh: unknown option $1 (see the comment at the top)" >&2; exit 2 ;;
  esac
done
case "$shards" in '' | *[!0-9]* | 0) echo "submit.sh: --shards $shards: expected a whole number >= 1" >&2; exit 2 ;; esac
command -v sbatch >/dev/null 2>&1 || { echo "submit.sh: sbatch not found (no Slurm here)" >&2; exit 2; }
[ -x "$reflex" ] || { echo "submit.sh: $reflex: not an executable; build it or give --reflex" >&2; exit 2; }
has_file=0
for a in "${args[@]}"; do case "$a" in -*) ;; *) has_file=1 ;; esac; done
if [ "$has_file" -eq 0 ]; then
  mapfile -t defaults < <(LC_ALL=C ls "$here"/../*.yaml)
  args=("${defaults[@]}" "${args[@]}")
fi
reflex=$(realpath "$reflex")
mkdir -p "$out/slurm"
out=$(realpath "$out")
# Validate before anything is queued (exit 2 with the file's error).
files=()
for a in "${args[@]}"; do case "$a" in -*) ;; *) files+=("$a") ;; esac; done
"$reflex" validate "${files[@]}" >/dev/null
rm -rf "$out/shards"
printf '%s\n' "${args[@]}" >"$out/slurm/args"
: >"$out/slurm/report_args"
for a in "${args[@]}"; do
  case "$a" in --no-images | --no-plots) echo "$a" >>"$out/slurm/report_args" ;; esac
done
export REFLEX="$reflex" REFLEX_OUT="$out"
array=$(sbatch --parsable --export=ALL --array="1-$shards" --output="$out/slurm/shard-%a.log" \
  "${extra[@]}" "$here/suite.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" \
  --output="$out/slurm/merge.log" "${extra[@]}" "$here/merge.sbatch")
merge=${merge%%;*}
echo "array job: $array ($shards shards into $out/shards)"
echo "merge job: $merge (after the array: $out/summary.md, $out/report.html)"
