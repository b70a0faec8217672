# Scale: 50 robots build a 1000-block 10x10x10 box on a larger site with more depots.
defaults:
  - site_schema  # every field of envs/config.py SiteConfig, typed (registered by arl.cli)
  - _self_

name: site50x1000
structure: box10x10x10
n_robots: 50
site: {size: 40.0, n_depots: 12, n_chargers: 8, charger_capacity: 4}
robot: {battery_capacity: 20000.0, reach: 2.8}
