# The Radish 2D-laser logs (intel, aces: 180-beam SICK over 180 deg, 5 Hz) as MRPT's carmen2rawlog
# writes them: without a laser_front_laser_resolution PARAM in the CARMEN log it assumes 0.5 deg
# per beam and records a 90 deg aperture, which bends every wall. Everything else is the default
# (planar mode is chosen automatically for 2D range scans).
preprocess:
  laser_2d_aperture_deg: 180
