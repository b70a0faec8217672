# Two trials over two parameters, for the tests: arl tune tune=smoke algo=iql env=site_small ...
name: smoke
trials: 2
storage: null
seed: 0
startup_trials: 1
prune: true
warmup_evaluations: 1
space:
  lr: {low: 1.0e-4, high: 1.0e-2, log: true}
  num_cells: {choices: [16, 32]}
