# The search space of `arl tune tune=iql` (issue 11 §5): the DQN learner's main parameters. Each
# trial trains with the command line's train.* budget and is scored by its best evaluation on
# train.eval_seed (selection seeds); see arl/tune.py. Run, for example:
#   arl tune tune=iql algo=iql env=site10x100 train.iterations=150 train.eval_every=50 output=results/tuning/iql
name: iql
trials: 20  # finished (complete or pruned) trials of the study, over all its workers
storage: null  # null: OUTPUT/study.db (SQLite) | journal: OUTPUT/journal.log (several processes on one machine) | an RDB URL
seed: 0  # the TPE sampler's seed
startup_trials: 5  # random trials before TPE, and trials before the median pruner acts
prune: true  # stop a trial whose intermediate evaluation is worse than the median of earlier trials
warmup_evaluations: 1  # evaluations of a trial before it may be pruned
space:
  lr: {low: 1.0e-4, high: 3.0e-3, log: true}
  gamma: {low: 0.85, high: 0.99}
  num_cells: {choices: [64, 128, 256]}
  updates_per_batch: {choices: [4, 8, 16]}
  eps_frames: {low: 20000, high: 200000, log: true, int: true}
  tau: {low: 0.002, high: 0.05, log: true}
