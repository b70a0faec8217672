# @package algo
# The parameters of iql tuned by `arl tune` (7 completed trials of 20; best: trial 11, selection score 220.7).
# Copy to configs/tuned/NAME.yaml and use with: algo=iql tuned=NAME (laid over the algo's own fields).
lr: 0.0012664034066949164
gamma: 0.9461621046562257
num_cells: 128
updates_per_batch: 16
eps_frames: 78002
tau: 0.023113332774910816
