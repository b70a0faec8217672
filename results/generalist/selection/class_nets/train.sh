#!/usr/bin/env bash
# class_nets screen: demo_heavy/train.sh's command (the shipped recipe + lookahead's demonstrations on 2 of
# the 8 sites for the first 200,000 frames, DQfD margin loss) with one set of networks per robot class
# (algo.nets=class) and only the heavy carriers demonstrated (train.demo_robots=heavy, which also leaves
# the light-fleet episodes undemonstrated), 360 iterations (460,800 frames). usage: [OUT=DIR] train.sh SEED
S=$1
OUT=${OUT:-/work/runs/select/cn_s$S}
cd "$(dirname "$0")/../../../.."
export WANDB_MODE=disabled WANDB_SILENT=true
exec .venv/bin/arl train algo=iql env=site10x100 reward=hierarchical seed=$S train.scenarios=generalist \
  env.obs.use_classes=true env.obs.use_deliveries=true train.n_envs=8 train.steps_per_env=160 \
  train.eval_every=60 train.eval_episodes=4 train.eval_scenarios=8 train.checkpoint_every=100 \
  train.threads=1 train.keep_evaluated=true algo.eps_frames=100000 algo.lr=0.0005 \
  algo.updates_per_batch=16 algo.encoder=slots train.time_budget=0 train.iterations=360 \
  train.demonstrator=lookahead train.demo_sites=2 algo.demo_weight=1.0 algo.demo_margin=0.1 \
  train.demo_frames=200000 algo.nets=class train.demo_robots=heavy train.progress=false output=$OUT
