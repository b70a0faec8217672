# Each robot is down 20% of the time on average (the paper's robustness claim), mean repair 20 s.
defaults:
  - failures_schema  # name + the fault fields of envs/config.py FaultConfig, typed
  - _self_

name: downtime20
downtime_fraction: 0.2
mean_repair_time: 20.0
permanent_fraction: 0.0
comm_dropout: 0.0
sensor_noise: 0.0
