# ptq baseline (algos/baselines/ptq.py)
name: ptq
recharge_below: 0.2  # go recharge below this battery share
