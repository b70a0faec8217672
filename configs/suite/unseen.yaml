# The generalists' test split of structures (issue 10 §5): one generated structure per family, at
# a generator seed below 1000 (training draws seeds >= 1000, envs/scenarios.py TRAIN_SEEDS), with
# the features varied, and the shipped structures other than the paper's box. Fixed before any
# generalist was evaluated. Baselines run with the parameters chosen on the allocation suite.
name: unseen
doc: seven generated structures of unseen seeds and three shipped ones, with varied features
scenarios:
  courtyard:
    env: site10x100
    doc: gen:courtyard/seed:7, every depot stocks every block
    structure: gen:courtyard/seed:7
  l_shape:
    env: site10x100
    doc: gen:l_shape/seed:7, nearest supply
    structure: gen:l_shape/seed:7
    site: {depot_supply: nearest}
  u_shape:
    env: site10x100
    doc: gen:u_shape/seed:7, two types with typed supply on 3 depots
    structure: gen:u_shape/seed:7
    site: {depot_supply: typed, n_depots: 3}
    blocks: {n_types: 2}
  buildings:
    env: site10x100
    doc: gen:buildings/seed:7, 2 depots with nearest supply
    structure: gen:buildings/seed:7
    site: {depot_supply: nearest, n_depots: 2}
  terrace:
    env: site10x100
    doc: gen:terrace/seed:7/nx:12 with deliveries (25% at the start, batches of 6 about every 20 s); nx 12 lies outside the training range (a terrace's seed only splits its steps, so seeds alone do not keep it apart)
    structure: gen:terrace/seed:7/nx:12
    deliveries: {initial: 0.25, batch: 6, interval: 20.0}
  towers:
    env: site10x100
    doc: gen:towers/seed:7, odd layers 15 kg blocks for 3 heavy carriers, typed supply
    structure: gen:towers/seed:7
    site: {depot_supply: typed}
    blocks: {n_types: 2, heavy_mass: 15.0}
    fleet: {n_heavy: 3}
  heightmap:
    env: site10x100
    doc: gen:heightmap/seed:7, typed supply with stripes of 2 types, 10% downtime
    structure: gen:heightmap/seed:7
    site: {depot_supply: typed}
    blocks: {n_types: 2, assignment: stripes}
    faults: {downtime_fraction: 0.1}
  pyramid:
    env: site10x100
    doc: the shipped pyramid7
    structure: pyramid7
  wall:
    env: site10x100
    doc: the shipped wall10x3, nearest supply
    structure: wall10x3
    site: {depot_supply: nearest}
  tower:
    env: site10x100
    doc: the shipped tower2x8
    structure: tower2x8
params: allocation  # the parameters chosen on the allocation suite (results/baseline_params), not on these scenarios
