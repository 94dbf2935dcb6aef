# The Radish 2D-laser logs (intel, aces: 180-beam SICK over 180 deg, 5 Hz) as MRPT's carmen2rawlog
# writes them: without a laser_front_laser_resolution PARAM in the CARMEN log it assumes 0.5 deg
# per beam and records a 90 deg aperture, which bends every wall. Everything else is the default
# (planar mode is chosen automatically for 2D range scans) but the normals' neighbourhood and
# the cycle stop.
preprocess:
  laser_2d_aperture_deg: 180
  # k = 20 (the 3D default: ~2.5 point spacings around a point of a surface) spans 20 of a 2D
  # scan's 180 points, 11 % of the scan: corners are rounded and Intel's rooms smear. 8 keeps the
  # neighbourhood a few spacings along the curve. Measured (session-7 note): k 6, 7, 8, 10, 20 on
  # intel and aces with and without odometry; 8 is the only value with no broken run of the four.
  normals:
    k: 8
# A 2D scan-to-map alignment runs to max_iterations on 3-7 % of the scans, alternating between two
# correspondence sets; stopping such a cycle at the mean of its poses (issue-14 note, session 12;
# 10 starts per log, mean map cells at 0.1 m off -> on, paired difference +- its standard error):
# aces 19499 -> 19568 (+69 +- 434), intel 18862 -> 18587 (-275 +- 461), without odometry aces
# 20599 -> 21116 (+517 +- 229), intel 21488 -> 21315 (-172 +- 1065); capped alignments 24825 ->
# 257 over the 40 runs, 4-6 % less time per scan.
scan_to_scan:
  stop_on_cycle: true
scan_to_map:
  stop_on_cycle: true
