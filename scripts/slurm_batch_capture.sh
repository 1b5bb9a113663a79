#!/usr/bin/env bash
# Example: capture a folder of videos on a Slurm cluster as a job array. Each array task runs
# `geomocap batch capture --shard i/N` and takes the videos whose index in name order k has
# k % N == i, so the tasks share the work without talking to each other; they all write into
# the same --out folder (one set of files per clip, so they never collide).
#
#   sbatch scripts/slurm_batch_capture.sh                  # VIDEOS, OUT, GEOMOCAP as below
#   sbatch --export=ALL,VIDEOS=/data/takes,OUT=/data/clips scripts/slurm_batch_capture.sh
#
# Rerunning the same array resumes: clips whose stamp (a hash of the video's bytes, the capture
# options and the geomocap version) matches are skipped, so a task killed at its time limit or
# a failed video only costs what is left. Check the summary table at the end of each task's
# output, or OUT/NAME.log for one clip.
#
# Adapt the four tasks (--array=0-3) and the cores per task to your cluster; keep the array
# starting at 0 with step 1 (the shard index below is the task id minus the array's first id).
#
#SBATCH --job-name=geomocap-capture
#SBATCH --array=0-3
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --output=geomocap-capture-%A_%a.out
# Ask Slurm for SIGINT to geomocap 90 s before the time limit: it stops starting clips, lets the
# running captures remove their temporary files, prints the table and exits 130; the next
# submission resumes where it stopped.
#SBATCH --signal=B:INT@90

set -euo pipefail

VIDEOS=${VIDEOS:-$HOME/takes}          # a folder of .mp4 .avi .mkv .webm .mov (or use --manifest FILE)
OUT=${OUT:-$HOME/clips}                # NAME.bvh, NAME.glb, NAME.report.json, NAME.log, NAME.done
GEOMOCAP=${GEOMOCAP:-geomocap}         # the geomocap binary, e.g. build/src/cli/geomocap

: "${SLURM_ARRAY_TASK_ID:?run me with sbatch (a job array), or set SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT}"
: "${SLURM_ARRAY_TASK_COUNT:?run me with sbatch (a job array)}"
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
shard="${index}/${SLURM_ARRAY_TASK_COUNT}"

echo "geomocap batch capture: shard ${shard} on $(hostname), ${SLURM_CPUS_PER_TASK:-1} cores"
# exec: geomocap itself receives Slurm's signal (see --signal above). Everything after "--" is
# given to every capture (geomocap capture --help).
exec "${GEOMOCAP}" batch capture --folder "${VIDEOS}" --out "${OUT}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "${shard}" --quiet \
  -- --target unity --height 1.75
