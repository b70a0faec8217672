#!/usr/bin/env bash
# Plays one policy, or classical methods, on the validation suite (rule.txt), into runs/LABEL/:
#   bash results/generalist/selection/validation_suite/play.sh LABEL ALGOS [CHECKPOINT]
#   e.g. play.sh shipped_s0 iql results/generalist/iql_slots/checkpoints/best.pt
#        play.sh classical ptq,planner,lookahead,cbba,auction,greedy
set -euo pipefail
label=$1 algos=$2 checkpoint=${3:-}
here=results/generalist/selection/validation_suite
start=$(date +%s)
WANDB_MODE=disabled .venv/bin/arl benchmark suite=validation "algos=[$algos]" ${checkpoint:+checkpoint=$checkpoint} \
  eval.episodes=8 eval.seed=7000 eval.progress=false output=$here/runs/$label >/dev/null
echo "$label $algos ${checkpoint:--} $(date -u -d @$start +%H:%M:%S) $(( $(date +%s) - start ))s" >> $here/times.txt
