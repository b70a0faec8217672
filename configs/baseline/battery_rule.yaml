# The battery rule every rule-based baseline shares (BatteryRuleConfig in algos/base.py); each
# configs/algo/<baseline>.yaml lists this file in its defaults.
recharge_below: 0.2  # go recharge below this battery share
recharge_when_idle: true  # with no task offered at all (none open, or none in stock), top up the battery; false: wait
