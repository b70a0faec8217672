# Independent DQN learners sharing one network (parameter sharing; algos/iql.py).
defaults:
  - /learner/dqn@_here_  # the shared learner settings (configs/learner/dqn.yaml)
  - _self_
name: iql_shared
