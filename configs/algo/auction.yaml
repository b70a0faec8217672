# auction baseline (algos/baselines/auction.py)
name: auction
recharge_below: 0.2  # go recharge below this battery share
