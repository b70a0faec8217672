# State ablation (issue 11 §4, notebooks/state_ablation.ipynb): the full observation against one
# without the global progress vector s_global, one with a stale s_global (a broadcast every 20 s
# instead of 5 s), one without the task features s_task and one without the local features
# s_local; same learner, budget, site and test seeds as the reward ablation. The observation
# switches travel with the checkpoint, so each variant is evaluated as it was trained. Full run:
# 5 variants x 3 seeds x 409,600 frames (about 6 minutes each on one core, 1.5 core-hours) plus the
# evaluations.
name: state
doc: the observation without s_global, with a stale s_global, without s_task and without s_local
base: [algo=iql, env=site10x100, env.site.n_depots=2, env.site.depot_supply=nearest, reward=hierarchical,
       train.n_envs=8, train.steps_per_env=160, train.iterations=320, train.eval_every=40,
       train.eval_episodes=5, train.threads=1, algo.eps_frames=100000, algo.lr=0.0005, algo.updates_per_batch=16]
variants:
  full: []
  no_global: [env.obs.use_global=false]
  stale_global: [env.obs.broadcast_period=20.0]
  no_task: [env.obs.use_task=false]
  no_local: [env.obs.use_local=false]
seeds: [0, 1, 2]
suite: ablation
episodes: 20
eval_seed: 0
reference: full
classical: [ptq, lookahead, greedy]
quick:  # a smoke run of the same code path (each key replaces the one above)
  base: [algo=iql, env=site_small, reward=hierarchical, train.n_envs=2, train.steps_per_env=8, train.iterations=2,
         train.eval_every=2, train.eval_episodes=1]
  variants:
    full: []
    no_global: [env.obs.use_global=false]
  seeds: [0, 1]
  suite: smoke
  episodes: 1
  classical: [ptq]
