#!/usr/bin/env bash
# A skinray turntable on a Slurm cluster: a job array whose task K renders every N-th frame
# from frame K (skinray turntable --shard auto: K is the task's SLURM_ARRAY_TASK_ID), then a job
# that assembles the GIF once every task has succeeded. Submit both from the folder where the
# frames should go (N below must match --array=0-(N-1)):
#
#   array=$(sbatch --parsable --array=0-3 turntable.sbatch)
#   sbatch --dependency=afterok:$array --kill-on-invalid-dep=yes --output=skinray-assemble-%j.log \
#     turntable.sbatch assemble
#
# A cancelled or failed task makes the assembly job fail its dependency, and
# --kill-on-invalid-dep=yes removes it instead of leaving it pending forever. Resubmit the
# task (sbatch --array=K turntable.sbatch: frames already complete are skipped) and the
# assembly job again. Each variable below may also be set in the environment of sbatch.
#SBATCH --job-name=skinray-turntable
#SBATCH --cpus-per-task=1
#SBATCH --output=skinray-turntable-%A_%a.log

# --- Edit these ---------------------------------------------------------------------------
SKINRAY=${SKINRAY:-skinray}              # the skinray executable
MODEL=${MODEL:-}                         # glTF file; empty: the built-in character
FRAMES=${FRAMES:-24}                     # frames of the whole turntable
SHARDS=${SHARDS:-4}                      # tasks of the array: --array=0-(SHARDS-1)
OUT=${OUT:-turntable_frames}             # folder of the frames
GIF=${GIF:-turntable.gif}                # the assembled GIF
MP4=${MP4:-}                             # also an MP4 (needs ffmpeg on the nodes); empty: none
OPTIONS=${OPTIONS:-"--size 640x480 --spp 4"}  # any other turntable options (split at spaces)
# -------------------------------------------------------------------------------------------

set -euo pipefail
threads=${SLURM_CPUS_PER_TASK:-0}  # stay within the task's allocation (0: all cores)
if [ "${1:-}" = assemble ]; then
  exec "$SKINRAY" turntable --assemble -o "$OUT" --gif "$GIF" ${MP4:+--mp4 "$MP4"}
fi
# shellcheck disable=SC2086  # MODEL and OPTIONS are meant to split into words
exec "$SKINRAY" turntable $MODEL --frames "$FRAMES" --shard auto --shard-count "$SHARDS" \
  --threads "$threads" -o "$OUT" $OPTIONS
