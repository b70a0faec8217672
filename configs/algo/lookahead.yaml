# Centralized rolling-horizon assignment (algos/baselines/lookahead.py)
defaults:
  - /baseline/battery_rule@_here_  # the shared battery rule (configs/baseline/battery_rule.yaml)
  - _self_
name: lookahead
horizon: 20.0  # plan for robots and tasks that become free within this many seconds (s); 0 = the planner
replan_interval: 0.0  # shortest simulated time between two replannings (s); 0 = every decision event
max_wait: 10.0  # longest the plan keeps a deciding robot with a valid offer waiting (s); then it takes its best task now
