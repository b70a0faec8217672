# The benchmark suite of issue 10: scenarios where the choice of task matters, fixed before any
# learner was tuned on them. Every scenario builds on a shipped one (configs/env/) and changes
# only the fields given; observations are not part of a scenario (set env.obs on the command line).
# Leverage of each scenario, measured: README "Scenario suite". Run:
#   arl benchmark suite=allocation 'algos=[ptq,planner,lookahead,cbba,auction,greedy]'
name: allocation
doc: nine scenarios over the features of issue 10, from the paper's box to a 20-robot site of 300 blocks
scenarios:
  paper:
    env: site10x100
    doc: the paper's setting unchanged (10 robots, the 5x5x4 box, every depot stocks every block)
  sparse_depots:
    env: site10x100
    doc: two depots, each block stocked only at its nearest one
    site: {n_depots: 2, depot_supply: nearest}
  typed_courtyard:
    env: site10x100
    doc: a generated courtyard (142 blocks) of two block types, each stocked at two of the four depots
    structure: gen:courtyard/seed:1
    site: {depot_supply: typed}
    blocks: {n_types: 2}
  heavy_fleet:
    env: site10x100
    doc: odd layers are 15 kg blocks only the 3 slow heavy carriers can lift; two types, typed supply
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  deliveries:
    env: site10x100
    doc: typed supply, and each depot holds 30% of its blocks at the start and gets the rest in batches of 6 about every 20 s
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
  u_shape:
    env: site10x100
    doc: a generated U (122 blocks, 4 layers) with every depot stocking every block
    structure: gen:u_shape/seed:1
  heightmap:
    env: site10x100
    doc: a generated height map (124 blocks, 4 layers), each block stocked at its nearest depot
    structure: gen:heightmap/seed:2
    site: {depot_supply: nearest}
  large:
    env: site10x100
    doc: 20 robots build a 10x10x3 box (300 blocks) on a 32 m site with 6 depots and 6 chargers, nearest supply; a 2.8 m arm reaches the box's centre
    structure: gen:box/nx:10/ny:10/nz:3
    n_robots: 20
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  faults:
    env: site10x100
    doc: the deliveries scenario with 20% downtime per robot and 10% of messages lost
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
    faults: {downtime_fraction: 0.2, comm_dropout: 0.1}
# Each method's parameters, chosen on this suite's selection seeds (eval.seed 5000, 5 episodes per
# scenario) by benchmarks/select_baseline_params.py, the same search for every method:
# results/baseline_params/selection.md. Reported results use other seeds (eval.seed 0).
params:
  ptq: {recharge_below: 0.2, recharge_when_idle: true}
  greedy: {recharge_below: 0.1, recharge_when_idle: false}
  auction: {recharge_below: 0.1, recharge_when_idle: true}
  planner: {replan_interval: 0.0, recharge_below: 0.1, recharge_when_idle: true}
  lookahead: {horizon: 10.0, recharge_below: 0.1, recharge_when_idle: false}
  cbba: {bundle_length: 2, recharge_below: 0.1, recharge_when_idle: false}
