hydra:
  run:
    dir: .
  sweep:
    dir: .
    subdir: .
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    root:
      level: ERROR
    disable_existing_loggers: true
  job_logging:
    version: 1
    root:
      level: ERROR
    disable_existing_loggers: true
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: null
  overrides:
    hydra:
    - hydra.mode=MULTIRUN
    task:
    - env=site_small
    - structure_file=/tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/mine.yaml
    - eval.episodes=1
    - eval.seed=0,1
    - output=/tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/multi
  job:
    name: cli
    chdir: false
    override_dirname: env=site_small,eval.episodes=1,eval.seed=0,1,output=/tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/multi,structure_file=/tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/mine.yaml
    id: ???
    num: ???
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/configs
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      reward: hierarchical
      structure: null
      failures: none
      algo: ptq
      env: site_small
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: disabled
      hydra/hydra_logging: disabled
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
env:
  name: site_small
  structure: small12
  n_robots: 3
  robot:
    radius: 0.3
    mass: 20.0
    max_speed: 1.5
    max_accel: 1.0
    battery_capacity: 6000.0
    reach: 2.1
    battery_reserve: 0.05
  energy:
    rolling_coeff: 0.05
    drive_efficiency: 0.8
    lift_efficiency: 0.7
    idle_power: 5.0
    gravity: 9.81
  site:
    size: 12.0
    n_depots: 2
    depot_capacity: 1
    depot_supply: all
    n_chargers: 2
    charger_capacity: 2
    charge_power: 200.0
    clearance: 0.35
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
    n_candidates: 4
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
    broadcast_period: 5.0
    n_near_robots: 3
    n_near_blocks: 3
    n_layer_bins: 8
  episode:
    time_limit: null
    time_limit_factor: 3.0
  reward:
    tau: 1.0
    k: 0.01
    lam: 10.0
    credit: team
algo:
  name: ptq
  recharge_below: 0.2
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
structure_file: /tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/mine.yaml
algos:
- ptq
- planner
- auction
- greedy
- random
eval:
  episodes: 1
  seed: 0
  progress: true
seed: 0
checkpoint: null
resume: null
train:
  n_envs: 8
  steps_per_env: 32
  iterations: 100
  eval_every: 25
  eval_episodes: 5
  eval_seed: 10000
  checkpoint_every: 25
  progress: true
logger:
  csv: true
  wandb:
    mode: offline
    project: arl-dta
output: /tmp/pytest-of-root/pytest-32/popen-gw1/test_structure_by_path_and_mul0/multi
overwrite: false
