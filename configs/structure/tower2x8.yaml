# A slender 2 x 2 tower, 8 layers high (32 blocks): long dependency chains, little parallelism.
name: tower2x8
block: {size: 0.4, mass: 5.0}
generator: {type: tower, width: 2, height: 8}
