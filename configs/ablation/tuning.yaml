# Tuned against default parameters (issue 11 §5): iql with the algo's defaults against iql with
# the parameters `arl tune` found (configs/tuned/iql_sparse_depots.yaml), each trained with the
# study's own trial budget (102k frames) on training seeds 1-3 (the study trained on seed 0) and
# evaluated on the ablation suite's test seeds. Full run: 2 variants x 3 seeds x ~2 min of
# training plus the evaluations (about 16 minutes on one core). Run from Python:
#   from arl.ablation import load_ablation, run_ablation
#   run_ablation(load_ablation("tuning"), "results/tuning/iql/comparison")
name: tuning
doc: iql with its default parameters against the parameters tuned by arl tune on the sparse-depots box
base: [algo=iql, env=site10x100, env.site.n_depots=2, env.site.depot_supply=nearest, reward=hierarchical,
       train.n_envs=8, train.steps_per_env=160, train.iterations=80, train.eval_every=20, train.eval_episodes=5,
       train.threads=1]
variants:
  default: []
  tuned: [tuned=iql_sparse_depots]
seeds: [1, 2, 3]
suite: ablation
episodes: 20
eval_seed: 0
reference: default
classical: [ptq, planner, lookahead, cbba, auction, greedy]
quick:  # a smoke run of the same code path (each key replaces the one above)
  base: [algo=iql, env=site_small, reward=hierarchical, train.n_envs=2, train.steps_per_env=8, train.iterations=2,
         train.eval_every=2, train.eval_episodes=1]
  seeds: [1, 2]
  suite: smoke
  episodes: 1
  classical: [ptq]
