# Generated structures for training over many structures (issue 10): a family drawn uniformly, each
# parameter uniformly from its [lo, hi] (a single value fixes it), and a random seed. Sizes are
# chosen to give about 30-150 blocks, around site10x100's 100, on the default 24 m site.
name: train
families:
  courtyard: {nx: [6, 12], ny: [6, 12], thickness: [1, 2], height: [2, 4], gates: [0, 3]}
  l_shape: {length: [6, 12], width: [2, 3], height: [2, 5]}
  u_shape: {length: [6, 12], width: [2, 3], height: [2, 5]}
  buildings: {count: [2, 4], size: [3, 5], height: [2, 6], spacing: [1, 3]}
  terrace: {nx: [5, 10], ny: [3, 6], height: [2, 5]}
  towers: {count: [4, 9], width: [1, 2], height: [3, 8], spacing: [1, 2]}
  heightmap: {nx: [5, 9], ny: [5, 9], height: [2, 6], smooth: [0, 2]}
