# A small, fast scenario for tests: 3 robots, the 12-block test structure, a smaller site.
name: site_small
structure: small12
n_robots: 3
site: {size: 12.0, n_depots: 2, n_chargers: 2}
decision: {n_candidates: 4}
