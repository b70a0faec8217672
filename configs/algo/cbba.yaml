# Consensus-Based Bundle Algorithm baseline (algos/baselines/cbba.py)
defaults:
  - /baseline/battery_rule@_here_  # the shared battery rule (configs/baseline/battery_rule.yaml)
  - _self_
name: cbba
bundle_length: 3  # most tasks in a robot's bundle; 1 = a consensus auction of single tasks
discount: 0.99  # reward of a task done C s from now: discount ** C
max_rounds: 50  # consensus rounds per decision epoch at most
