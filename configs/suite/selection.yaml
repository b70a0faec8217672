# The generalists' selection suite: a second set of twins of the test split's scenarios, built by
# validation.yaml's rule with generator seeds >= 600 (not drawing a structure of the test split or
# of the validation suite), boxes of 7x4x4 and 12x8x3, pyramid base 6, wall 9x3, tower 2x7. It is
# what training may choose best.pt on (train.eval_suite=selection), so that the validation suite
# stays a decision set nothing was selected on. Fixed 2026-12-22 from the suites' definitions only,
# before any policy was played on it. Run:
#   arl train ... train.eval_suite=selection
name: selection
split: selection  # train.eval_suite may choose best.pt on it (on no other split)
doc: nineteen more twins of the test split's scenarios (seeds 600+), for choosing best.pt during training
scenarios:
  a_paper:
    env: site10x100
    doc: twin of allocation's paper; a 7x4x4 box (112 blocks), every depot stocks every block
    structure: gen:box/nx:7/ny:4/nz:4
  a_sparse_depots:
    env: site10x100
    doc: twin of sparse_depots; the 7x4x4 box, two depots, each block stocked only at its nearest one
    structure: gen:box/nx:7/ny:4/nz:4
    site: {n_depots: 2, depot_supply: nearest}
  a_typed_courtyard:
    env: site10x100
    doc: twin of typed_courtyard; gen:courtyard/seed:607 (152 blocks), two types each stocked at two of the four depots
    structure: gen:courtyard/seed:607
    site: {depot_supply: typed}
    blocks: {n_types: 2}
  a_heavy_fleet:
    env: site10x100
    doc: twin of heavy_fleet; the 7x4x4 box, odd layers 15 kg blocks for the 3 slow heavy carriers, typed supply
    structure: gen:box/nx:7/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  a_deliveries:
    env: site10x100
    doc: twin of deliveries; the 7x4x4 box, typed supply, 30% at the start and batches of 6 about every 20 s
    structure: gen:box/nx:7/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
  a_u_shape:
    env: site10x100
    doc: twin of allocation's u_shape; gen:u_shape/seed:601 (128 blocks), every depot stocks every block
    structure: gen:u_shape/seed:601
  a_heightmap:
    env: site10x100
    doc: twin of allocation's heightmap; gen:heightmap/seed:600 (117 blocks), nearest supply
    structure: gen:heightmap/seed:600
    site: {depot_supply: nearest}
  a_large:
    env: site10x100
    doc: twin of large; 20 robots build a 12x8x3 box (288 blocks) on the 32 m site with 6 depots and 6 chargers, nearest supply, 2.8 m reach
    structure: gen:box/nx:12/ny:8/nz:3
    n_robots: 20
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  a_faults:
    env: site10x100
    doc: twin of faults; a_deliveries with 20% downtime per robot and 10% of messages lost
    structure: gen:box/nx:7/ny:4/nz:4
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 6, interval: 20.0}
    faults: {downtime_fraction: 0.2, comm_dropout: 0.1}
  u_courtyard:
    env: site10x100
    doc: twin of unseen's courtyard; gen:courtyard/seed:606 (170 blocks), every depot stocks every block
    structure: gen:courtyard/seed:606
  u_l_shape:
    env: site10x100
    doc: twin of l_shape; gen:l_shape/seed:607 (108 blocks), nearest supply
    structure: gen:l_shape/seed:607
    site: {depot_supply: nearest}
  u_u_shape:
    env: site10x100
    doc: twin of unseen's u_shape; gen:u_shape/seed:613 (160 blocks), two types with typed supply on 3 depots
    structure: gen:u_shape/seed:613
    site: {depot_supply: typed, n_depots: 3}
    blocks: {n_types: 2}
  u_buildings:
    env: site10x100
    doc: twin of buildings; gen:buildings/seed:600 (98 blocks), 2 depots with nearest supply
    structure: gen:buildings/seed:600
    site: {depot_supply: nearest, n_depots: 2}
  u_terrace:
    env: site10x100
    doc: twin of terrace; gen:terrace/seed:601/nx:11 (112 blocks; nx 11 outside the training range like the test's 12) with deliveries (25% at the start, batches of 6 about every 20 s)
    structure: gen:terrace/seed:601/nx:11
    deliveries: {initial: 0.25, batch: 6, interval: 20.0}
  u_towers:
    env: site10x100
    doc: twin of towers; gen:towers/seed:602 (108 blocks), odd layers 15 kg blocks for 3 heavy carriers, typed supply
    structure: gen:towers/seed:602
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  u_heightmap:
    env: site10x100
    doc: twin of unseen's heightmap; gen:heightmap/seed:601 (119 blocks), typed supply with stripes of 2 types, 10% downtime
    structure: gen:heightmap/seed:601
    site: {depot_supply: typed}
    blocks: {n_types: 2, assignment: stripes}
    faults: {downtime_fraction: 0.1}
  u_pyramid:
    env: site10x100
    doc: twin of pyramid; gen:pyramid/base:6 (56 blocks, 3 layers)
    structure: gen:pyramid/base:6
  u_wall:
    env: site10x100
    doc: twin of wall; gen:wall/length:9/height:3 (27 blocks), nearest supply
    structure: gen:wall/length:9/height:3
    site: {depot_supply: nearest}
  u_tower:
    env: site10x100
    doc: twin of tower; gen:tower/width:2/height:7 (28 blocks)
    structure: gen:tower/width:2/height:7
params: allocation  # the parameters chosen on the allocation suite, as the test split plays them
