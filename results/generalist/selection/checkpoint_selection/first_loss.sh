#!/usr/bin/env bash
# One iteration of the shipped seed-0 recipe at the checked-out commit (the repo's .venv, an editable install); exit 0
# if its first logged loss equals the shipped run's (results/generalist/iql_slots, 0.06073156441561878), 1 otherwise,
# 125 (git bisect's skip) if it does not run.
cd "$(dirname "$0")/../../../.."  # the repository root
export WANDB_MODE=disabled WANDB_SILENT=true
O=/tmp/bisect_run; rm -rf $O
timeout 600 .venv/bin/arl train algo=iql env=site10x100 reward=hierarchical seed=0 train.scenarios=generalist \
  env.obs.use_classes=true env.obs.use_deliveries=true algo.encoder=slots train.n_envs=8 \
  train.steps_per_env=160 train.eval_every=60 train.eval_episodes=4 train.eval_scenarios=8 \
  train.threads=1 algo.eps_frames=100000 algo.lr=0.0005 algo.updates_per_batch=16 train.iterations=1 \
  train.progress=false logger.wandb.mode=disabled output=$O > /tmp/bisect_last.log 2>&1 || exit 125
v=$(head -1 $O/logs/scalars/train/loss.csv | cut -d, -f2)
echo "$(git rev-parse --short HEAD) $v" >> /tmp/bisect_trace.txt
[ "$v" = "0.06073156441561878" ]
