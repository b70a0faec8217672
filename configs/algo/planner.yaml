# Centralized min-cost assignment planner (algos/baselines/planner.py)
defaults:
  - /baseline/battery_rule@_here_  # the shared battery rule (configs/baseline/battery_rule.yaml)
  - _self_
name: planner
replan_interval: 0.0  # shortest simulated time between two replannings (s); 0 = every decision event
