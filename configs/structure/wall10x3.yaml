# A straight wall, 10 blocks long and 3 high (30 blocks).
name: wall10x3
block: {size: 0.4, mass: 5.0}
generator: {type: wall, length: 10, height: 3}
