#!/usr/bin/env bash
# SEIL on every seed (cpu protocol): Block Stacking, the same 10 demonstrations, torch seeds
# 0-7; then the main job, `seil run --seed S`, for S = 0-7. Resumable: run it again and it
# skips finished runs and resumes an interrupted one from its last.ckpt.
#   experiments/every_seed_cpu.sh [OUT]   (default results/every_seed_cpu)
# Another binary (so a rebuild does not disturb a long run): SEIL=PATH.
# Extra training settings for the Block Stacking runs (an ablation): SEIL_TRAIN_CONFIG=FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/every_seed_cpu}
seil=${SEIL:-./build/seil}
config=()
[ -n "${SEIL_TRAIN_CONFIG:-}" ] && config=(--config "$SEIL_TRAIN_CONFIG")

data=$out/block_stacking/data
[ -f "$data/summary.json" ] || $seil collect --task block_stacking --episodes 10 --seed 1 --out "$data"
for s in 0 1 2 3 4 5 6 7; do
  run=$out/block_stacking/seil/seed$s
  [ -f "$run/summary.json" ] && continue
  $seil train --data "$data/demos.h5" --method seil --seed "$s" --out "$run" "${config[@]}"
done
for s in 0 1 2 3 4 5 6 7; do
  run=$out/main_job/seed$s
  [ -f "$run/summary.json" ] && continue
  $seil run --out "$run" --seed "$s"
done
