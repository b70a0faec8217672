# greedy baseline (algos/baselines/greedy.py)
name: greedy
recharge_below: 0.2  # go recharge below this battery share
