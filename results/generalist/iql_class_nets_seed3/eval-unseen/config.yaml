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
  recharge_below: 0.2
  recharge_when_idle: true
  name: ptq
failures:
  downtime_fraction: 0.0
  mean_repair_time: 20.0
  permanent_fraction: 0.0
  comm_dropout: 0.0
  sensor_noise: 0.0
  name: none
suite:
  name: unseen
  doc: seven generated structures of unseen seeds and three shipped ones, with varied
    features
  scenarios:
    courtyard:
      env: site10x100
      doc: gen:courtyard/seed:7, every depot stocks every block
      structure: gen:courtyard/seed:7
    l_shape:
      env: site10x100
      doc: gen:l_shape/seed:7, nearest supply
      structure: gen:l_shape/seed:7
      site:
        depot_supply: nearest
    u_shape:
      env: site10x100
      doc: gen:u_shape/seed:7, two types with typed supply on 3 depots
      structure: gen:u_shape/seed:7
      site:
        depot_supply: typed
        n_depots: 3
      blocks:
        n_types: 2
    buildings:
      env: site10x100
      doc: gen:buildings/seed:7, 2 depots with nearest supply
      structure: gen:buildings/seed:7
      site:
        depot_supply: nearest
        n_depots: 2
    terrace:
      env: site10x100
      doc: gen:terrace/seed:7/nx:12 with deliveries (25% at the start, batches of
        6 about every 20 s); nx 12 lies outside the training range (a terrace's seed
        only splits its steps, so seeds alone do not keep it apart)
      structure: gen:terrace/seed:7/nx:12
      deliveries:
        initial: 0.25
        batch: 6
        interval: 20.0
    towers:
      env: site10x100
      doc: gen:towers/seed:7, odd layers 15 kg blocks for 3 heavy carriers, typed
        supply
      structure: gen:towers/seed:7
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        heavy_mass: 15.0
      fleet:
        n_heavy: 3
    heightmap:
      env: site10x100
      doc: gen:heightmap/seed:7, typed supply with stripes of 2 types, 10% downtime
      structure: gen:heightmap/seed:7
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        assignment: stripes
      faults:
        downtime_fraction: 0.1
    pyramid:
      env: site10x100
      doc: the shipped pyramid7
      structure: pyramid7
    wall:
      env: site10x100
      doc: the shipped wall10x3, nearest supply
      structure: wall10x3
      site:
        depot_supply: nearest
    tower:
      env: site10x100
      doc: the shipped tower2x8
      structure: tower2x8
  params: allocation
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
- iql
params: null
eval:
  episodes: 20
  seed: 0
  progress: true
seed: 0
checkpoint: results/generalist/iql_class_nets_seed3/checkpoints/best.pt
resume: null
train:
  n_envs: 8
  steps_per_env: 32
  iterations: 100
  eval_every: 25
  eval_episodes: 5
  eval_seed: 10000
  checkpoint_every: 25
  time_budget: 0
  threads: 0
  scenarios: null
  eval_scenarios: 4
  keep_evaluated: false
  demonstrator: null
  demo_sites: 1
  demo_frames: 0
  demo_scenarios: all
  demo_robots: all
  progress: true
logger:
  csv: true
  wandb:
    mode: offline
    project: arl-dta
output: results/generalist/iql_class_nets_seed3/eval-unseen
overwrite: false
