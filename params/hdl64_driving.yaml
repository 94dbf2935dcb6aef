# HDL-64E / 64-beam car at 10 Hz (KITTI-like urban driving, up to ~25 m/s). Only the differences from
# the built-in defaults are listed: steps up to 2.5 m per scan are plausible, so the per-step rejection
# thresholds and the scan-to-scan gate are widened; the outdoor map window is larger.
preprocess:
  max_range: 100.0
scan_to_scan:
  max_correspondence_distance: 1.5
  max_speed: 30.0
scan_to_map:
  max_speed: 30.0
map:
  window_half_size: 80.0
  recenter_distance: 40.0
