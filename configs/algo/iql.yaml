# Independent DQNs, one per robot: the paper's method (algos/iql.py). Train with `arl train algo=iql`.
defaults:
  - /learner/dqn@_here_  # the shared learner settings (configs/learner/dqn.yaml)
  - _self_
name: iql
