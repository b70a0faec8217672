# The scalability grid of issue 11 §3: teams of 5, 10, 20 and 50 robots x structures of 50, 100, 300
# and 1000 blocks (boxes; generated where no shipped one fits). The site grows with the structure by
# one rule, taken from the shipped scenarios of each size: up to 100 blocks the paper's site (24 m,
# 4 depots, 4 chargers, every depot stocks every block); 300 blocks the allocation suite's `large`
# (32 m, 6 depots, 6 chargers, nearest supply, 2.8 m reach); 1000 blocks site50x1000's (40 m,
# 12 depots, 8 chargers serving 4 robots each, 20 kJ batteries, 2.8 m reach, nearest supply). The
# team size changes nothing else. Fixed before any learner was evaluated on it; no learner trains on
# it. Baselines run with the parameters chosen on the teams suite (5 to 50 robots). Run:
#   arl benchmark suite=scalability 'algos=[ptq,planner,lookahead,cbba,auction,greedy,iql_shared]' checkpoint=...
name: scalability
doc: teams of 5, 10, 20 and 50 robots on boxes of 50, 100, 300 and 1000 blocks, the site scaled with the structure
scenarios:
  r5_b50:
    env: site10x100
    doc: 5 robots, 50 blocks
    n_robots: 5
    structure: gen:box/nx:5/ny:5/nz:2
  r10_b50:
    env: site10x100
    doc: 10 robots, 50 blocks
    n_robots: 10
    structure: gen:box/nx:5/ny:5/nz:2
  r20_b50:
    env: site10x100
    doc: 20 robots, 50 blocks
    n_robots: 20
    structure: gen:box/nx:5/ny:5/nz:2
  r50_b50:
    env: site10x100
    doc: 50 robots, 50 blocks
    n_robots: 50
    structure: gen:box/nx:5/ny:5/nz:2
  r5_b100:
    env: site10x100
    doc: 5 robots, 100 blocks
    n_robots: 5
    structure: box5x5x4
  r10_b100:
    env: site10x100
    doc: 10 robots, 100 blocks
    n_robots: 10
    structure: box5x5x4
  r20_b100:
    env: site10x100
    doc: 20 robots, 100 blocks
    n_robots: 20
    structure: box5x5x4
  r50_b100:
    env: site10x100
    doc: 50 robots, 100 blocks
    n_robots: 50
    structure: box5x5x4
  r5_b300:
    env: site10x100
    doc: 5 robots, 300 blocks
    n_robots: 5
    structure: gen:box/nx:10/ny:10/nz:3
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  r10_b300:
    env: site10x100
    doc: 10 robots, 300 blocks
    n_robots: 10
    structure: gen:box/nx:10/ny:10/nz:3
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  r20_b300:
    env: site10x100
    doc: 20 robots, 300 blocks
    n_robots: 20
    structure: gen:box/nx:10/ny:10/nz:3
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  r50_b300:
    env: site10x100
    doc: 50 robots, 300 blocks
    n_robots: 50
    structure: gen:box/nx:10/ny:10/nz:3
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  r5_b1000:
    env: site10x100
    doc: 5 robots, 1000 blocks
    n_robots: 5
    structure: box10x10x10
    site: {size: 40.0, n_depots: 12, n_chargers: 8, charger_capacity: 4, depot_supply: nearest}
    robot: {reach: 2.8, battery_capacity: 20000.0}
  r10_b1000:
    env: site10x100
    doc: 10 robots, 1000 blocks
    n_robots: 10
    structure: box10x10x10
    site: {size: 40.0, n_depots: 12, n_chargers: 8, charger_capacity: 4, depot_supply: nearest}
    robot: {reach: 2.8, battery_capacity: 20000.0}
  r20_b1000:
    env: site10x100
    doc: 20 robots, 1000 blocks
    n_robots: 20
    structure: box10x10x10
    site: {size: 40.0, n_depots: 12, n_chargers: 8, charger_capacity: 4, depot_supply: nearest}
    robot: {reach: 2.8, battery_capacity: 20000.0}
  r50_b1000:
    env: site10x100
    doc: 50 robots, 1000 blocks
    n_robots: 50
    structure: box10x10x10
    site: {size: 40.0, n_depots: 12, n_chargers: 8, charger_capacity: 4, depot_supply: nearest}
    robot: {reach: 2.8, battery_capacity: 20000.0}
params: teams
