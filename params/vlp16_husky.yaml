# NeBula-style Husky (wheeled, ~1 m/s) with VLP-16 lidars in tunnels/caves, as in the LOCUS 2.0 paper:
# 16 rings are sparse, so fewer points survive the voxel grid at the same leaf; the robot is slow.
preprocess:
  min_range: 0.5
  max_range: 80.0
  voxel:
    n_desired: 3000
scan_to_scan:
  max_correspondence_distance: 1.0
  max_translation: 1.0
  max_rotation: 1.0
scan_to_map:
  max_iterations: 20
map:
  window_half_size: 50.0
  recenter_distance: 25.0
