# NeBula-style Spot (legged, one VLP-16): the original runs 25 scan-to-submap iterations on Spot;
# legged motion is jerkier, so the yaw recovery search is kept wide.
preprocess:
  min_range: 0.5
  max_range: 60.0
scan_to_map:
  max_iterations: 25
recovery:
  max_yaw_deg: 60.0
map:
  window_half_size: 40.0
  recenter_distance: 20.0
body_filter:            # the Spot box of the LOCUS 2.0 reference
  enabled: true
  min_x: -0.8
  max_x: 0.8
  min_y: -0.3
  max_y: 0.3
  min_z: -0.6
  max_z: 0.5
