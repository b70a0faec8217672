# random baseline (algos/baselines/random.py)
name: random

