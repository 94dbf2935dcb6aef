# The Radish 2D-laser logs (intel, aces: 180-beam SICK over 180 deg, 5 Hz) as MRPT's carmen2rawlog
# writes them: params/default.yaml (planar mode is chosen automatically for 2D range scans, with
# its own normals neighbourhood, preprocess.normals.k_2d) with the one thing these files get
# wrong. Without a laser_front_laser_resolution PARAM in the CARMEN log carmen2rawlog assumes
# 0.5 deg per beam and records a 90 deg aperture, which bends every wall.
#
# Until session 18 this file stood alone: every key it did not set took the built-in (LOCUS 2.0
# paper) value, so none of default.yaml's estimator settings (tracking velocity, normal tilt,
# map normal refinement, ...) reached the 2D runs. Measured on scripts/protocol_2d.sh (6 starts
# per log and mode; with the same session's recovery veto): translation lost where the estimate
# sticks, without odometry, intel 54.5 -> 6.6 m and aces 43.3 -> 3.1 m (with odometry 5.6 -> 2.8
# and 0.9 -> 1.1 m); see the session-18 issue-16 note.
base: default.yaml
preprocess:
  laser_2d_aperture_deg: 180
