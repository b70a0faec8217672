# The generalists' validation suite (issue 10 §5): a decision set built like the test split. Every
# scenario is the twin of one test scenario of `allocation` (a_*) or `unseen` (u_*): the same
# scenario fields (supply, depots, block types, fleet, deliveries, faults, team, site) on another
# structure. Seeded families take the first generator seed >= 500 that is not a twin already, does
# not draw a test structure (l_shape's seed 509 draws unseen's seed 7 again) and whose structure is
# within 15% of the test structure's block count; seeds 500-999 are neither
# trained on (training draws >= 1000, envs/scenarios.py TRAIN_SEEDS) nor in any test suite. The
# test split's fixed shapes (the 5x5x4 box, pyramid7, wall10x3, tower2x8) become the same shapes
# of other sizes. Fixed 2026-12-22 from the suites' definitions only, before any policy was played
# on it. It is played with eval.seed 7000 (the test split plays 0, the baseline parameters were
# chosen on 5000). Training selects on its sibling, selection.yaml (seeds 600+), never on this one,
# so that no policy was chosen on the set that decides. Run:
#   arl benchmark suite=validation 'algos=[iql]' checkpoint=... eval.episodes=8 eval.seed=7000
name: validation
split: validation  # recipes are decided on it; train.eval_suite refuses it (it takes split: selection only)
doc: nineteen twins of the test split's scenarios on structures and seeds the test split and training never use
scenarios:
  a_paper:
    env: site10x100
    doc: twin of allocation's paper; a 6x4x4 box (96 blocks), every depot stocks every block
    structure: gen:box/nx:6/ny:4/nz:4
  a_sparse_depots:
    env: site10x100
    doc: twin of sparse_depots; the 6x4x4 box, two depots, each block stocked only at its nearest one
    structure: gen:box/nx:6/ny:4/nz:4
    site: {n_depots: 2, depot_supply: nearest}
  a_typed_courtyard:
    env: site10x100
    doc: twin of typed_courtyard; gen:courtyard/seed:500 (132 blocks), two types each stocked at two of the four depots
    structure: gen:courtyard/seed:500
    site: {depot_supply: typed}
    blocks: {n_types: 2}
  a_heavy_fleet:
    env: site10x100
    doc: twin of heavy_fleet; the 6x4x4 box, odd layers 15 kg blocks for the 3 slow heavy carriers, typed supply
    structure: gen:box/nx:6/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  a_deliveries:
    env: site10x100
    doc: twin of deliveries; the 6x4x4 box, typed supply, 30% at the start and batches of 6 about every 20 s
    structure: gen:box/nx:6/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
  a_u_shape:
    env: site10x100
    doc: twin of allocation's u_shape; gen:u_shape/seed:500 (108 blocks), every depot stocks every block
    structure: gen:u_shape/seed:500
  a_heightmap:
    env: site10x100
    doc: twin of allocation's heightmap; gen:heightmap/seed:500 (127 blocks), nearest supply
    structure: gen:heightmap/seed:500
    site: {depot_supply: nearest}
  a_large:
    env: site10x100
    doc: twin of large; 20 robots build an 11x9x3 box (297 blocks) on the 32 m site with 6 depots and 6 chargers, nearest supply, 2.8 m reach
    structure: gen:box/nx:11/ny:9/nz:3
    n_robots: 20
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  a_faults:
    env: site10x100
    doc: twin of faults; a_deliveries with 20% downtime per robot and 10% of messages lost
    structure: gen:box/nx:6/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
    faults: {downtime_fraction: 0.2, comm_dropout: 0.1}
  u_courtyard:
    env: site10x100
    doc: twin of unseen's courtyard; gen:courtyard/seed:501 (156 blocks), every depot stocks every block
    structure: gen:courtyard/seed:501
  u_l_shape:
    env: site10x100
    doc: twin of l_shape; gen:l_shape/seed:511 (108 blocks), nearest supply
    structure: gen:l_shape/seed:511
    site: {depot_supply: nearest}
  u_u_shape:
    env: site10x100
    doc: twin of unseen's u_shape; gen:u_shape/seed:509 (156 blocks), two types with typed supply on 3 depots
    structure: gen:u_shape/seed:509
    site: {depot_supply: typed, n_depots: 3}
    blocks: {n_types: 2}
  u_buildings:
    env: site10x100
    doc: twin of buildings; gen:buildings/seed:508 (100 blocks), 2 depots with nearest supply
    structure: gen:buildings/seed:508
    site: {depot_supply: nearest, n_depots: 2}
  u_terrace:
    env: site10x100
    doc: twin of terrace; gen:terrace/seed:500/nx:11 (120 blocks; nx 11 outside the training range like the test's 12) with deliveries (25% at the start, batches of 6 about every 20 s)
    structure: gen:terrace/seed:500/nx:11
    deliveries: {initial: 0.25, batch: 6, interval: 20.0}
  u_towers:
    env: site10x100
    doc: twin of towers; gen:towers/seed:509 (112 blocks), odd layers 15 kg blocks for 3 heavy carriers, typed supply
    structure: gen:towers/seed:509
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  u_heightmap:
    env: site10x100
    doc: twin of unseen's heightmap; gen:heightmap/seed:501 (137 blocks), typed supply with stripes of 2 types, 10% downtime
    structure: gen:heightmap/seed:501
    site: {depot_supply: typed}
    blocks: {n_types: 2, assignment: stripes}
    faults: {downtime_fraction: 0.1}
  u_pyramid:
    env: site10x100
    doc: twin of pyramid; gen:pyramid/base:8 (120 blocks, 4 layers like pyramid7's 84)
    structure: gen:pyramid/base:8
  u_wall:
    env: site10x100
    doc: twin of wall; gen:wall/length:11/height:3 (33 blocks), nearest supply
    structure: gen:wall/length:11/height:3
    site: {depot_supply: nearest}
  u_tower:
    env: site10x100
    doc: twin of tower; gen:tower/width:2/height:9 (36 blocks)
    structure: gen:tower/width:2/height:9
params: allocation  # the parameters chosen on the allocation suite, as the test split plays them
