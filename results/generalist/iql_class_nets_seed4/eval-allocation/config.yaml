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
  name: allocation
  doc: nine scenarios over the features of issue 10, from the paper's box to a 20-robot
    site of 300 blocks
  scenarios:
    paper:
      env: site10x100
      doc: the paper's setting unchanged (10 robots, the 5x5x4 box, every depot stocks
        every block)
    sparse_depots:
      env: site10x100
      doc: two depots, each block stocked only at its nearest one
      site:
        n_depots: 2
        depot_supply: nearest
    typed_courtyard:
      env: site10x100
      doc: a generated courtyard (142 blocks) of two block types, each stocked at
        two of the four depots
      structure: gen:courtyard/seed:1
      site:
        depot_supply: typed
      blocks:
        n_types: 2
    heavy_fleet:
      env: site10x100
      doc: odd layers are 15 kg blocks only the 3 slow heavy carriers can lift; two
        types, typed supply
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        heavy_mass: 15.0
      fleet:
        n_heavy: 3
    deliveries:
      env: site10x100
      doc: typed supply, and each depot holds 30% of its blocks at the start and gets
        the rest in batches of 6 about every 20 s
      site:
        depot_supply: typed
      blocks:
        n_types: 2
      deliveries:
        initial: 0.3
        batch: 6
        interval: 20.0
    u_shape:
      env: site10x100
      doc: a generated U (122 blocks, 4 layers) with every depot stocking every block
      structure: gen:u_shape/seed:1
    heightmap:
      env: site10x100
      doc: a generated height map (124 blocks, 4 layers), each block stocked at its
        nearest depot
      structure: gen:heightmap/seed:2
      site:
        depot_supply: nearest
    large:
      env: site10x100
      doc: 20 robots build a 10x10x3 box (300 blocks) on a 32 m site with 6 depots
        and 6 chargers, nearest supply; a 2.8 m arm reaches the box's centre
      structure: gen:box/nx:10/ny:10/nz:3
      n_robots: 20
      site:
        size: 32.0
        n_depots: 6
        n_chargers: 6
        depot_supply: nearest
      robot:
        reach: 2.8
    faults:
      env: site10x100
      doc: the deliveries scenario with 20% downtime per robot and 10% of messages
        lost
      site:
        depot_supply: typed
      blocks:
        n_types: 2
      deliveries:
        initial: 0.3
        batch: 6
        interval: 20.0
      faults:
        downtime_fraction: 0.2
        comm_dropout: 0.1
  params:
    ptq:
      recharge_below: 0.2
      recharge_when_idle: true
    greedy:
      recharge_below: 0.1
      recharge_when_idle: false
    auction:
      recharge_below: 0.1
      recharge_when_idle: true
    planner:
      replan_interval: 0.0
      recharge_below: 0.1
      recharge_when_idle: true
    lookahead:
      horizon: 10.0
      recharge_below: 0.1
      recharge_when_idle: false
    cbba:
      bundle_length: 2
      recharge_below: 0.1
      recharge_when_idle: false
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
checkpoint: results/generalist/iql_class_nets_seed4/checkpoints/best.pt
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
output: results/generalist/iql_class_nets_seed4/eval-allocation
overwrite: false
