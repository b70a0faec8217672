# 10% downtime, 10% permanent failures, 20% communication dropout and 0.1 sensor noise together.
defaults:
  - failures_schema  # name + the fault fields of envs/config.py FaultConfig, typed
  - _self_

name: combined
downtime_fraction: 0.1
mean_repair_time: 20.0
permanent_fraction: 0.1
comm_dropout: 0.2
sensor_noise: 0.1
