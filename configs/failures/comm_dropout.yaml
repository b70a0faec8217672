# Each robot misses 30% of global broadcasts; planner assignments and auction bids are lost at the same rate.
defaults:
  - failures_schema  # name + the fault fields of envs/config.py FaultConfig, typed
  - _self_

name: comm_dropout
downtime_fraction: 0.0
mean_repair_time: 20.0
permanent_fraction: 0.0
comm_dropout: 0.3
sensor_noise: 0.0
