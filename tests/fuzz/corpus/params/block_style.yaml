keyframes:
  translation: 2.0
  rotation: 0.5
map:
  window_half_size: 30
  recenter_distance: 10
  voxel_leaf: 0
recovery:
  enabled: false
