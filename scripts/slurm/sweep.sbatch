#!/bin/bash
# particles sweep as a Slurm job array: one shard of the sweep per array task, then a merge job.
#
#   sbatch --array=0-3 scripts/slurm/sweep.sbatch SCENE.toml -o DIR --vary KEY=V1,V2,… [sweep options]
#
# Array task I of N runs  particles sweep … --shard I/N --resume  (the runs j with j mod N = I;
# --resume, so that a requeued task keeps the runs it finished). The array's first task submits
# the merge: a job that starts once every task has ended (--dependency=afterany:<array job>) and
# runs  particles sweep … --merge , which writes DIR/summary.csv from all the run folders. The
# merge exits 1, with the unfinished runs as "pending" rows, if a task failed or was cancelled;
# `sbatch … --merge` again (or `particles sweep … --resume` anywhere) finishes the job.
#
# - The array must be 0-(N-1), step 1 (--array=0-3, not 1-4 or 0-6:2): the task id is the shard.
# - SCENE and DIR are read relative to the submit directory, and DIR must be on a file system
#   that every node sees. Each task's runs share its --cpus-per-task (the sweep reads
#   SLURM_CPUS_PER_TASK and fills it: runs at once × threads per run).
# - PARTICLES: the particles binary (default: particles on PATH); exported to the tasks.
# - PARTICLES_SWEEP_NO_MERGE=1: submit no merge job (where jobs may not submit jobs); then
#   sbatch --dependency=afterany:<array job> --wrap "particles sweep … --merge"
#
#SBATCH --job-name=particles-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=particles-sweep-%A_%a.out

set -euo pipefail
particles=${PARTICLES:-particles}

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1) sweep.sbatch SCENE -o DIR --vary …}"
count=${SLURM_ARRAY_TASK_COUNT:?}
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-$((count - 1))}" != $((count - 1)) ] ||
   [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
  echo "sweep.sbatch: the array must be 0-$((count - 1)) with step 1 (task id = shard), got" \
       "${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}:${SLURM_ARRAY_TASK_STEP:-?}" >&2
  exit 2
fi

if [ "$SLURM_ARRAY_TASK_ID" = 0 ] && [ "${PARTICLES_SWEEP_NO_MERGE:-0}" != 1 ]; then
  # --wrap, not this file: its #SBATCH --array line would make the merge an array too.
  # Quoted for the /bin/sh that runs a --wrap script: 'text', with ' written as '\''.
  merge=""
  for word in "$particles" sweep "$@" --merge; do merge+="'${word//\'/\'\\\'\'}' "; done
  merge_job=$(sbatch --parsable --dependency="afterany:$SLURM_ARRAY_JOB_ID" --job-name=particles-sweep-merge \
                     --cpus-per-task=1 --output="particles-sweep-${SLURM_ARRAY_JOB_ID}_merge.out" --wrap="$merge")
  echo "sweep.sbatch: merge job $merge_job runs after array job $SLURM_ARRAY_JOB_ID: $merge"
fi

echo "sweep.sbatch: task $SLURM_ARRAY_TASK_ID of $count on $(hostname), ${SLURM_CPUS_PER_TASK:-?} CPUs"
exec "$particles" sweep "$@" --shard "$SLURM_ARRAY_TASK_ID/$count" --resume
