# greedy baseline (algos/baselines/greedy.py)
defaults:
  - /baseline/battery_rule@_here_  # the shared battery rule (configs/baseline/battery_rule.yaml)
  - _self_
name: greedy
