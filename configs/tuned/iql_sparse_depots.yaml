# @package algo
# iql tuned by arl tune on the sparse-depots box (site10x100, 2 depots, nearest supply), 20 trials of 102k
# frames each (results/tuning/iql/, README "Result: Bayesian tuning"); best: trial 11, selection score 220.7.
# Use with: arl train algo=iql tuned=iql_sparse_depots ...
lr: 0.0012664034066949164
gamma: 0.9461621046562257
num_cells: 128
updates_per_batch: 16
eps_frames: 78002
tau: 0.023113332774910816
