# Centralized min-cost assignment planner (algos/baselines/planner.py)
name: planner
replan_interval: 0.0  # shortest simulated time between two replannings (s); 0 = every decision event
recharge_below: 0.2  # send a robot to recharge below this battery share
