#!/usr/bin/env bash
# selection study: the shipped recipe (encoder=slots), 360 iterations (460,800 frames), every evaluated policy kept,
# training-time validation on 32 scenarios x 1 episode. usage: [OUT=DIR] train.sh SEED [overrides]
S=$1; shift 1
cd /work/main
export WANDB_MODE=disabled WANDB_SILENT=true
exec .venv/bin/arl train algo=iql env=site10x100 reward=hierarchical seed=$S train.scenarios=generalist \
  env.obs.use_classes=true env.obs.use_deliveries=true algo.encoder=slots train.n_envs=8 \
  train.steps_per_env=160 train.eval_every=60 train.eval_episodes=1 train.eval_scenarios=32 \
  train.checkpoint_every=100 train.threads=1 train.keep_evaluated=true algo.eps_frames=100000 \
  algo.lr=0.0005 algo.updates_per_batch=16 train.time_budget=0 train.iterations=360 \
  train.progress=false output=${OUT:-/work/runs/select/sel_s$S} "$@"
