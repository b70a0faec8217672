# A tiny suite for tests and quick checks of `arl benchmark suite=...`: three small scenarios.
name: smoke
doc: site_small as shipped, with typed supply, material deliveries and downtime, and with two robots
scenarios:
  small:
    env: site_small
    doc: the test scenario unchanged
  small_dynamic:
    env: site_small
    doc: typed supply (2 types, one per depot), deliveries, 10% downtime
    site: {depot_supply: typed}
    blocks: {n_types: 2}
    deliveries: {initial: 0.3, batch: 2, interval: 8.0}
    faults: {downtime_fraction: 0.1}
  small_pair:
    env: site_small
    doc: two robots instead of three
    n_robots: 2
params:  # chosen per method for this suite (here only to test that they apply)
  greedy: {recharge_below: 0.1}
