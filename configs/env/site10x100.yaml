# The paper's setting: 10 identical robots build the 100-block 5x5x4 box.
defaults:
  - site_schema  # every field of envs/config.py SiteConfig, typed (registered by arl.cli)
  - _self_

name: site10x100
structure: box5x5x4
n_robots: 10
