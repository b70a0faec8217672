#!/usr/bin/env bash
# class_nets_more: one checkpoint (and optional classical methods) on the decision set fresh96, its episodes
# into ../marginal/fresh_LABEL_60000.csv and its tables into ../marginal/fresh_LABEL_60000.md.
# usage: val.sh LABEL CHECKPOINT [METHODS]   (METHODS: comma-separated, e.g. lookahead)
set -e
LABEL=$1 CKPT=$2 METHODS=${3:-}
cd "$(dirname "$0")/../../../.."
export WANDB_MODE=disabled WANDB_SILENT=true
M=results/generalist/selection/marginal
.venv/bin/python benchmarks/validate_checkpoints.py --distribution generalist --checkpoints "$CKPT" --fresh fresh96 \
  ${METHODS:+--methods $METHODS} --per-scenario $M/fresh_$LABEL.csv > $M/fresh_${LABEL}_60000.md
