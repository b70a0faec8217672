# A small, fast scenario for tests: 3 robots, the 12-block test structure, a smaller site.
defaults:
  - site_schema  # every field of envs/config.py SiteConfig, typed (registered by arl.cli)
  - _self_

name: site_small
structure: small12
n_robots: 3
site: {size: 12.0, n_depots: 2, n_chargers: 2}
decision: {n_candidates: 4}
