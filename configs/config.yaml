# Composed by `arl evaluate | benchmark | render`. Override any value as key=value, e.g.
#   arl evaluate algo=planner env=site_small failures=downtime20 eval.episodes=5 output=runs/x
defaults:
  - env: site10x100
  - algo: ptq
  - tuned: null  # tuned=NAME (configs/tuned/): learner parameters found by arl tune, laid over algo
  - failures: none
  - structure: null
  - suite: null  # arl benchmark suite=NAME (configs/suite/): every method on every scenario of the suite
  - sweep: null  # arl benchmark sweep=NAME (configs/sweep/): every method at every level of each fault
  - tune: null  # arl tune tune=NAME (configs/tune/): the search space of a Bayesian tuning study
  - reward: hierarchical  # used by training (reward transforms); evaluation reports TCT/EC/SR
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

# structure=NAME replaces the scenario's structure with a shipped one (configs/structure/);
# structure=path/to/file.yaml (any path with a / or ending in .yaml) loads a file of your own;
# structure=gen:FAMILY/NAME:VALUE/... generates one (arl/envs/generators.py).
structure_file: null
algos: [ptq, planner, auction, greedy, random]  # the methods `arl benchmark` compares
params: null  # arl benchmark without a suite: give each method the parameters chosen for this suite (e.g. allocation)
eval:
  episodes: 20  # episodes per method; every method gets the same episode seeds
  seed: 0  # the episode seeds derive from it
  progress: true  # show a progress bar over episodes
seed: 0  # arl train: seeds the networks, exploration and the training episodes
checkpoint: null  # evaluate / benchmark / render a learned algorithm (iql, iql_shared) from this file
resume: null  # arl train: continue the run in this folder from its checkpoints/last.pt; arl benchmark (suite/sweep): finish an interrupted one
train:  # arl train (arl/train.py TrainConfig)
  n_envs: 8  # sites stepped together: one policy call serves all their robots
  steps_per_env: 32  # decision epochs per site per iteration (each iteration starts fresh episodes)
  iterations: 100  # collection + update rounds
  eval_every: 25  # iterations between evaluations through the harness
  eval_episodes: 5  # episodes per evaluation
  eval_seed: 10000  # harness seed of those evaluations (training episodes use other seeds)
  checkpoint_every: 25  # iterations between checkpoints (and at the end, and at a stop)
  time_budget: 0  # wall seconds, then stop at an iteration boundary with a checkpoint (0: none; a resumed run gets a fresh budget)
  threads: 0  # torch intra-op threads of the updates (0: torch's default; collection always uses one)
  scenarios: null  # a scenario distribution (configs/scenario_distribution/, e.g. generalist): every training episode draws its scenario
  eval_scenarios: 4  # with scenarios (and no eval_suite): validation scenarios drawn from it (eval_seed) that evaluations play; best.pt is chosen on their mean normalized TCT
  eval_suite: null  # a suite with split: selection (configs/suite/, e.g. selection) whose scenarios evaluations play instead, with the run's obs and decision settings; best.pt is chosen on their mean normalized TCT
  keep_evaluated: false  # also keep the policy of every evaluation as checkpoints/eval_FRAMES.pt (model selection after the run, benchmarks/validate_checkpoints.py)
  demonstrator: null  # a rule-based method (its configs/algo/ YAML) that drives the first demo_sites sites of every collection (arl/demonstration.py); null = none
  demo_sites: 1  # with demonstrator: how many of the n_envs sites it drives
  demo_frames: 0  # with demonstrator: demonstrate in the collections that start before this many frames; 0 = the whole run
  demo_scenarios: all  # with demonstrator: all = demonstrate in every episode; heavy = only in those whose fleet has heavy carriers (the learner acts in the others)
  demo_robots: all  # with demonstrator: all = every robot of a demonstrated episode follows it; heavy = only the heavy carriers (the learner acts for the others)
  progress: true
logger:
  csv: true  # always written: RUN/logs/scalars/<group>/<name>.csv
  wandb:
    mode: offline  # offline (no account or network needed) | online | disabled
    project: arl-dta
output: null  # output folder (render: GIF path; train: the run folder); null picks one under outputs/
overwrite: false  # allow writing into an existing, non-empty output folder (or over a GIF)

hydra:
  run: {dir: .}
  sweep: {dir: '${sweep_dir:${output}}', subdir: .}  # where Hydra records a multirun (multirun.yaml)
  output_subdir: null
  job: {chdir: false}
