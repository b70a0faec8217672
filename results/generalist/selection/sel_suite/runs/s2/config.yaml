env:
  name: site10x100
  structure: box5x5x4
  n_robots: 10
  robot:
    radius: 0.3
    mass: 20.0
    max_speed: 1.5
    max_accel: 1.0
    battery_capacity: 6000.0
    reach: 2.1
    battery_reserve: 0.05
  fleet:
    n_heavy: 0
    heavy_speed: 1.0
    heavy_accel: 0.6
    heavy_battery: 9000.0
    heavy_payload: 20.0
    heavy_mass: 35.0
  energy:
    rolling_coeff: 0.05
    drive_efficiency: 0.8
    lift_efficiency: 0.7
    idle_power: 5.0
    gravity: 9.81
  site:
    size: 24.0
    n_depots: 4
    depot_capacity: 1
    depot_supply: all
    n_chargers: 4
    charger_capacity: 2
    charge_power: 200.0
    clearance: 0.35
  blocks:
    n_types: 1
    assignment: layer
    seed: 0
    heavy_mass: 0.0
  deliveries:
    initial: 1.0
    batch: 10
    interval: 30.0
    seed: 0
  task:
    pick_time: 2.0
    place_time: 3.0
    lift_time_per_layer: 1.0
    wait_time: 2.0
  physics:
    dt: 0.1
    max_interval: 10.0
    arrive_radius: 0.25
  decision:
    n_candidates: 8
    offer: mixed
    tie_break: eta
  faults:
    downtime_fraction: 0.0
    mean_repair_time: 20.0
    permanent_fraction: 0.0
    comm_dropout: 0.0
    sensor_noise: 0.0
  obs:
    use_local: true
    use_task: true
    use_global: true
    use_classes: true
    use_deliveries: true
    use_rivals: false
    use_backlog: false
    broadcast_period: 5.0
    n_near_robots: 3
    n_near_blocks: 3
    n_layer_bins: 8
  episode:
    time_limit: null
    time_limit_factor: 3.0
algo:
  depth: 2
  num_cells: 128
  lr: 0.0005
  gamma: 0.95
  discounting: epoch
  double_dqn: true
  target_update: soft
  tau: 0.01
  hard_period: 250
  eps_init: 1.0
  eps_end: 0.05
  eps_frames: 100000
  batch_size: 256
  buffer_size: 50000
  updates_per_batch: 16
  max_grad_norm: 10.0
  nets: robot
  encoder: slots
  n_step: 1
  n_step_unit: epoch
  demo_weight: 0.0
  demo_margin: 0.1
  name: iql
failures:
  downtime_fraction: 0.0
  mean_repair_time: 20.0
  permanent_fraction: 0.0
  comm_dropout: 0.0
  sensor_noise: 0.0
  name: none
reward:
  name: hierarchical
  terms:
    task_completion:
      tau: 1.0
    time_efficiency:
      k: 0.01
    collaboration:
      lam: 10.0
      credit: team
structure_file: null
algos:
- ptq
- planner
- auction
- greedy
- random
params: null
eval:
  episodes: 20
  seed: 0
  progress: true
seed: 2
checkpoint: null
resume: null
train:
  n_envs: 8
  steps_per_env: 160
  iterations: 360
  eval_every: 60
  eval_episodes: 4
  eval_seed: 10000
  checkpoint_every: 100
  time_budget: 0
  threads: 1
  scenarios: generalist
  eval_scenarios: 4
  eval_suite: selection
  keep_evaluated: true
  demonstrator: null
  demo_sites: 1
  demo_frames: 0
  demo_scenarios: all
  demo_robots: all
  progress: false
logger:
  csv: true
  wandb:
    mode: offline
    project: arl-dta
output: /work/runs/select/sel_s2
overwrite: false
