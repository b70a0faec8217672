# A stepped pyramid: 7x7, 5x5, 3x3, 1x1 layers (84 blocks).
name: pyramid7
block: {size: 0.4, mass: 5.0}
generator: {type: pyramid, base: 7}
