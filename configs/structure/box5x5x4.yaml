# The paper's default target: a solid 5 x 5 x 4 box of 100 standardized blocks.
name: box5x5x4
block: {size: 0.4, mass: 5.0}
generator: {type: box, nx: 5, ny: 5, nz: 4}
