# The paper's setting: 10 identical robots build the 100-block 5x5x4 box.
name: site10x100
structure: box5x5x4
n_robots: 10
