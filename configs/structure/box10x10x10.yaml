# A large 10 x 10 x 10 box of 1000 blocks, for the scale scenario site50x1000.
name: box10x10x10
block: {size: 0.4, mass: 5.0}
generator: {type: box, nx: 10, ny: 10, nz: 10}
