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
