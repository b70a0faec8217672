# The team-size test split of the shared generalist (issue 10 §5): teams of 5, 20 and 50 robots on
# scenarios of the allocation suite. iql_shared trains on teams of 5, 10 and 20
# (scenario_distribution/generalist_teams.yaml), never on these structures and seeds, and never on
# 50 robots. Fixed before the agent was evaluated. Baselines run with the parameters chosen on
# this suite's selection seeds (params, below). Run:
#   arl benchmark suite=teams 'algos=[ptq,planner,lookahead,cbba,auction,greedy,iql_shared]' checkpoint=...
name: teams
doc: teams of 5, 20 and 50 robots on the paper's box, sparse depots, a height map and the large site
scenarios:
  paper_5:
    env: site10x100
    doc: the paper's box with 5 robots
    n_robots: 5
  sparse_5:
    env: site10x100
    doc: sparse_depots (two depots, nearest supply) with 5 robots
    n_robots: 5
    site: {n_depots: 2, depot_supply: nearest}
  paper_20:
    env: site10x100
    doc: the paper's box with 20 robots
    n_robots: 20
  sparse_20:
    env: site10x100
    doc: sparse_depots with 20 robots
    n_robots: 20
    site: {n_depots: 2, depot_supply: nearest}
  heightmap_20:
    env: site10x100
    doc: the allocation suite's heightmap (gen:heightmap/seed:2, nearest supply) with 20 robots
    n_robots: 20
    structure: gen:heightmap/seed:2
    site: {depot_supply: nearest}
  large_20:
    env: site10x100
    doc: the allocation suite's large (300 blocks, 32 m, 6 depots and chargers, nearest supply), 20 robots
    structure: gen:box/nx:10/ny:10/nz:3
    n_robots: 20
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
  paper_50:
    env: site10x100
    doc: the paper's box with 50 robots (more robots than open tasks most of the time)
    n_robots: 50
  large_50:
    env: site10x100
    doc: the large site with 50 robots
    structure: gen:box/nx:10/ny:10/nz:3
    n_robots: 50
    site: {size: 32.0, n_depots: 6, n_chargers: 6, depot_supply: nearest}
    robot: {reach: 2.8}
# Each method's parameters, chosen on this suite's selection seeds (eval.seed 5000, 5 episodes per
# scenario) by benchmarks/select_baseline_params.py --suite teams, the same search for every method
# and the same as the allocation suite's: results/baseline_params/teams/selection.md. Reported
# results use eval.seed 0. Chosen here rather than taken from the allocation suite because
# recharge_when_idle, a 0.1-0.4% tie at 10 robots, decides the 50-robot teams: robots that wait
# for a task stand in the others' way, robots that top up their batteries leave the structure.
params:
  ptq: {recharge_below: 0.1, recharge_when_idle: true}
  greedy: {recharge_below: 0.1, recharge_when_idle: true}
  auction: {recharge_below: 0.2, recharge_when_idle: true}
  planner: {replan_interval: 0.0, recharge_below: 0.2, recharge_when_idle: true}
  lookahead: {horizon: 10.0, recharge_below: 0.1, recharge_when_idle: true}
  cbba: {bundle_length: 3, recharge_below: 0.1, recharge_when_idle: true}
