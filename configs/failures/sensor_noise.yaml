# Gaussian noise, std 0.2 m and 0.2 m/s, on observed positions and velocities.
defaults:
  - failures_schema  # name + the fault fields of envs/config.py FaultConfig, typed
  - _self_

name: sensor_noise
downtime_fraction: 0.0
mean_repair_time: 20.0
permanent_fraction: 0.0
comm_dropout: 0.0
sensor_noise: 0.2
