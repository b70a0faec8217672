# Multirun jobs as a SLURM job array through submitit (hydra-submitit-launcher), for sweeps that
# outgrow one machine: arl benchmark -m hydra/launcher=slurm hydra.launcher.partition=NAME eval.seed=0,1,2 ...
# Every job writes to OUTPUT/<job number>/ as in a local multirun; collect them with `arl collect OUTPUT`.
defaults:
  - submitit_slurm
timeout_min: 120  # one training run of the recipes is 60 minutes; evaluations take minutes
cpus_per_task: 2  # what the recipes were measured with
tasks_per_node: 1
mem_gb: 24
nodes: 1
partition: null  # your cluster's partition (required by most clusters)
array_parallelism: 64  # jobs of the array running at once
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
