#!/usr/bin/env bash
# One task of a Slurm job array running a rodilc study point by point
# (adapters/README.md). Every task runs the points TASK, TASK + STRIDE,
# TASK + 2 STRIDE, ... of the points file (STRIDE defaults to the array's size), so
# that a plan larger than the cluster's MaxArraySize still fits in one array.
#
#   rodilc study plan experiments/studies/robustness.yaml -o points.jsonl
#   n=$(wc -l < points.jsonl)
#   job=$(sbatch --parsable --array=0-$((n - 1)) adapters/slurm/study.sbatch points.jsonl results/studies/robustness)
#   sbatch --dependency=afterany:$job --wrap "rodilc study collect results/studies/robustness"
#
# Environment: RODILC (the binary, default `rodilc` on PATH); STRIDE (see above).
# A point that fails is recorded in its folder with its error and fails its task;
# a task killed by the scheduler loses only the point in flight: resubmit the
# array (finished points are skipped) and collect again.
#SBATCH --job-name=rodilc-study
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=rodilc-study-%A_%a.out
set -euo pipefail
if [ "$#" -ne 2 ]; then
  echo "error: usage: sbatch --array=0-(n-1) study.sbatch POINTS.jsonl OUTPUT_DIR" >&2
  exit 2
fi
points="$1"
output="$2"
rodilc="${RODILC:-rodilc}"
task="${SLURM_ARRAY_TASK_ID:?error: not a job-array task (submit with sbatch --array=0-(n-1))}"
count=$(grep -c . "$points")
stride="${STRIDE:-${SLURM_ARRAY_TASK_COUNT:-$count}}"
status=0
for ((index = task; index < count; index += stride)); do
  "$rodilc" study run-point "$points" --index "$index" --output "$output" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" || status=1
done
exit "$status"
