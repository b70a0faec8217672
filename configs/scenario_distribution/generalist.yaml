# The training distribution of the generalist agents (issue 10 §5): every training episode of every
# sub-env draws a structure (structure_distribution/train.yaml, generator seeds >= 1000 only), one
# variant (the scenario's features) and each choice. Ranges are around, not at, the suite's values:
# the suite (configs/suite/allocation.yaml) is the test split and is never trained on.
name: generalist
env: site10x100
structures: train
variants:
  - {}
  - {site: {depot_supply: nearest}}
  - {site: {depot_supply: typed}, blocks: {n_types: 2}}
  - {site: {depot_supply: typed}, blocks: {n_types: 2, assignment: stripes}}
  - {site: {depot_supply: typed}, blocks: {n_types: 2, heavy_mass: 12.0}, fleet: {n_heavy: 2}}
  - {site: {depot_supply: typed}, blocks: {n_types: 2, heavy_mass: 18.0}, fleet: {n_heavy: 4}}
  - {site: {depot_supply: typed}, blocks: {n_types: 2}, deliveries: {initial: 0.4, batch: 8, interval: 25.0}}
  - {site: {depot_supply: nearest}, deliveries: {initial: 0.2, batch: 5, interval: 15.0}}
choose:
  site.n_depots: [2, 3, 4]
