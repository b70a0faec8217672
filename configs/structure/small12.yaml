# A small 12-block structure for tests, written as layers (bottom layer first).
# '#' is a block, '.' is empty; every block above the ground needs a block directly below it.
name: small12
block: {size: 0.4, mass: 5.0}
layers:
  - |
    ###
    ###
    ##.
  - |
    ##.
    #..
    ...
  - |
    #..
    ...
    ...
