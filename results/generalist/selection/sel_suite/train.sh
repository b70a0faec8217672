#!/usr/bin/env bash
# sel_suite screen: the shipped recipe (README "the generalist iql with the slot encoder") for 360
# iterations (460,800 frames), every evaluated policy kept, its evaluations and best.pt on the
# selection suite (train.eval_suite=selection: 18 twins of the test split's scenarios, 4 episodes
# each) instead of 8 drawn scenarios. usage: [OUT=DIR] train.sh SEED
S=$1
OUT=${OUT:-/work/runs/select/sel_s$S}
cd "$(dirname "$0")/../../../.."
export WANDB_MODE=disabled WANDB_SILENT=true
exec .venv/bin/arl train algo=iql env=site10x100 reward=hierarchical seed=$S train.scenarios=generalist \
  env.obs.use_classes=true env.obs.use_deliveries=true train.n_envs=8 train.steps_per_env=160 \
  train.eval_every=60 train.eval_episodes=4 train.eval_suite=selection train.checkpoint_every=100 \
  train.threads=1 train.keep_evaluated=true algo.eps_frames=100000 algo.lr=0.0005 \
  algo.updates_per_batch=16 algo.encoder=slots train.time_budget=0 train.iterations=360 \
  train.progress=false output=$OUT
