# 10% of the robots (rounded; 1 of 10) fail for good at a uniform time in the first half of the limit.
defaults:
  - failures_schema  # name + the fault fields of envs/config.py FaultConfig, typed
  - _self_

name: permanent10
downtime_fraction: 0.0
mean_repair_time: 20.0
permanent_fraction: 0.1
comm_dropout: 0.0
sensor_noise: 0.0
