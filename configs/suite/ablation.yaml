# The test suite of the ablation notebooks (issue 11 §4): the allocation suite's sparse_depots, where
# the choice of task has leverage (PTQ 24% behind the best classical method, README "Scenario
# suite"), unchanged. The ablations train on the same site (configs/ablation/*.yaml) with training
# seeds; this suite plays it on eval.seed 0, which no training or selection uses. Run:
#   arl benchmark suite=ablation 'algos=[ptq,lookahead,greedy]'
name: ablation
doc: the allocation suite's sparse_depots (two depots, each block stocked only at its nearest one)
scenarios:
  sparse_depots:
    env: site10x100
    doc: two depots, each block stocked only at its nearest one
    site: {n_depots: 2, depot_supply: nearest}
params: allocation
