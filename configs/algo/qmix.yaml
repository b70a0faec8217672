# QMIX: per-robot DQNs trained through a monotonic mixing network on the global state (algos/qmix.py).
defaults:
  - /learner/dqn@_here_  # the shared learner settings (configs/learner/dqn.yaml)
  - _self_
name: qmix
mixing_embed_dim: 32  # QMIX mixing network width
