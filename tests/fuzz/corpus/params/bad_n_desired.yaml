preprocess:
  voxel:
    n_desired: 0
