# Reward ablation (issue 11 §4, notebooks/reward_ablation.ipynb): the paper's hierarchical reward
# against its variants (configs/reward/), each trained with 3 seeds on the same budget of samples
# (320 iterations of 8 x 160 frames = 409,600 frames, about 6 minutes on one core) on the ablation
# suite's site and evaluated on its test seeds. Full run: 6 variants x 3 seeds (about 1.8 core-hours
# of training, two runs at a time on the 2 dev cores) plus the evaluations. Run from Python:
#   from arl.ablation import load_ablation, run_ablation
#   run_ablation(load_ablation("reward"), "results/ablations/reward")
name: reward
doc: the hierarchical reward against completion-only, no time term, no collaboration term, individual and energy-aware rewards
base: [algo=iql, env=site10x100, env.site.n_depots=2, env.site.depot_supply=nearest, train.n_envs=8,
       train.steps_per_env=160, train.iterations=320, train.eval_every=40,
       train.eval_episodes=5, train.threads=1, algo.eps_frames=100000, algo.lr=0.0005, algo.updates_per_batch=16]
variants:
  hierarchical: [reward=hierarchical]
  completion_only: [reward=completion_only]
  no_time: [reward=no_time]
  no_collab: [reward=no_collab]
  hierarchical_individual: [reward=hierarchical_individual]
  energy_aware: [reward=energy_aware]
seeds: [0, 1, 2]
suite: ablation
episodes: 20
eval_seed: 0
reference: hierarchical
classical: [ptq, lookahead, greedy]
quick:  # a smoke run of the same code path (each key replaces the one above): two variants, two seeds, site_small
  base: [algo=iql, env=site_small, reward=hierarchical, train.n_envs=2, train.steps_per_env=8, train.iterations=2,
         train.eval_every=2, train.eval_episodes=1]
  variants:
    hierarchical: [reward=hierarchical]
    completion_only: [reward=completion_only]
  seeds: [0, 1]
  suite: smoke
  episodes: 1
  classical: [ptq]
