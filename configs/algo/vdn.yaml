# VDN: per-robot DQNs trained through the sum of their chosen values on the team reward (algos/qmix.py).
defaults:
  - /learner/dqn@_here_  # the shared learner settings (configs/learner/dqn.yaml)
  - _self_
name: vdn
