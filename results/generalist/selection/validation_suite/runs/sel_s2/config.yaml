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
  name: validation
  split: validation
  doc: nineteen twins of the test split's scenarios on structures and seeds the test
    split and training never use
  scenarios:
    a_paper:
      env: site10x100
      doc: twin of allocation's paper; a 6x4x4 box (96 blocks), every depot stocks
        every block
      structure: gen:box/nx:6/ny:4/nz:4
    a_sparse_depots:
      env: site10x100
      doc: twin of sparse_depots; the 6x4x4 box, two depots, each block stocked only
        at its nearest one
      structure: gen:box/nx:6/ny:4/nz:4
      site:
        n_depots: 2
        depot_supply: nearest
    a_typed_courtyard:
      env: site10x100
      doc: twin of typed_courtyard; gen:courtyard/seed:500 (132 blocks), two types
        each stocked at two of the four depots
      structure: gen:courtyard/seed:500
      site:
        depot_supply: typed
      blocks:
        n_types: 2
    a_heavy_fleet:
      env: site10x100
      doc: twin of heavy_fleet; the 6x4x4 box, odd layers 15 kg blocks for the 3 slow
        heavy carriers, typed supply
      structure: gen:box/nx:6/ny:4/nz:4
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        heavy_mass: 15.0
      fleet:
        n_heavy: 3
    a_deliveries:
      env: site10x100
      doc: twin of deliveries; the 6x4x4 box, typed supply, 30% at the start and batches
        of 6 about every 20 s
      structure: gen:box/nx:6/ny:4/nz:4
      site:
        depot_supply: typed
      blocks:
        n_types: 2
      deliveries:
        initial: 0.3
        batch: 6
        interval: 20.0
    a_u_shape:
      env: site10x100
      doc: twin of allocation's u_shape; gen:u_shape/seed:500 (108 blocks), every
        depot stocks every block
      structure: gen:u_shape/seed:500
    a_heightmap:
      env: site10x100
      doc: twin of allocation's heightmap; gen:heightmap/seed:500 (127 blocks), nearest
        supply
      structure: gen:heightmap/seed:500
      site:
        depot_supply: nearest
    a_large:
      env: site10x100
      doc: twin of large; 20 robots build an 11x9x3 box (297 blocks) on the 32 m site
        with 6 depots and 6 chargers, nearest supply, 2.8 m reach
      structure: gen:box/nx:11/ny:9/nz:3
      n_robots: 20
      site:
        size: 32.0
        n_depots: 6
        n_chargers: 6
        depot_supply: nearest
      robot:
        reach: 2.8
    a_faults:
      env: site10x100
      doc: twin of faults; a_deliveries with 20% downtime per robot and 10% of messages
        lost
      structure: gen:box/nx:6/ny:4/nz:4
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
    u_courtyard:
      env: site10x100
      doc: twin of unseen's courtyard; gen:courtyard/seed:501 (156 blocks), every
        depot stocks every block
      structure: gen:courtyard/seed:501
    u_l_shape:
      env: site10x100
      doc: twin of l_shape; gen:l_shape/seed:511 (108 blocks), nearest supply
      structure: gen:l_shape/seed:511
      site:
        depot_supply: nearest
    u_u_shape:
      env: site10x100
      doc: twin of unseen's u_shape; gen:u_shape/seed:509 (156 blocks), two types
        with typed supply on 3 depots
      structure: gen:u_shape/seed:509
      site:
        depot_supply: typed
        n_depots: 3
      blocks:
        n_types: 2
    u_buildings:
      env: site10x100
      doc: twin of buildings; gen:buildings/seed:508 (100 blocks), 2 depots with nearest
        supply
      structure: gen:buildings/seed:508
      site:
        depot_supply: nearest
        n_depots: 2
    u_terrace:
      env: site10x100
      doc: twin of terrace; gen:terrace/seed:500/nx:11 (120 blocks; nx 11 outside
        the training range like the test's 12) with deliveries (25% at the start,
        batches of 6 about every 20 s)
      structure: gen:terrace/seed:500/nx:11
      deliveries:
        initial: 0.25
        batch: 6
        interval: 20.0
    u_towers:
      env: site10x100
      doc: twin of towers; gen:towers/seed:509 (112 blocks), odd layers 15 kg blocks
        for 3 heavy carriers, typed supply
      structure: gen:towers/seed:509
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        heavy_mass: 15.0
      fleet:
        n_heavy: 3
    u_heightmap:
      env: site10x100
      doc: twin of unseen's heightmap; gen:heightmap/seed:501 (137 blocks), typed
        supply with stripes of 2 types, 10% downtime
      structure: gen:heightmap/seed:501
      site:
        depot_supply: typed
      blocks:
        n_types: 2
        assignment: stripes
      faults:
        downtime_fraction: 0.1
    u_pyramid:
      env: site10x100
      doc: twin of pyramid; gen:pyramid/base:8 (120 blocks, 4 layers like pyramid7's
        84)
      structure: gen:pyramid/base:8
    u_wall:
      env: site10x100
      doc: twin of wall; gen:wall/length:11/height:3 (33 blocks), nearest supply
      structure: gen:wall/length:11/height:3
      site:
        depot_supply: nearest
    u_tower:
      env: site10x100
      doc: twin of tower; gen:tower/width:2/height:9 (36 blocks)
      structure: gen:tower/width:2/height:9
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
  episodes: 8
  seed: 7000
  progress: false
seed: 0
checkpoint: /work/runs/select/sel_s2/checkpoints/best.pt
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
  eval_suite: null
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
output: results/generalist/selection/validation_suite/runs/sel_s2
overwrite: false
