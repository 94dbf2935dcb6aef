# NeBula-style Husky (wheeled, ~1 m/s) with VLP-16 lidars in tunnels/caves, as in the LOCUS 2.0 paper:
# 16 rings are sparse, so fewer points survive the voxel grid at the same leaf; the robot is slow.
preprocess:
  min_range: 0.5
  max_range: 80.0
  voxel:
    n_desired: 3000
scan_to_scan:
  max_correspondence_distance: 1.0
  max_speed: 10.0
  max_angular_speed: 10.0
scan_to_map:
  max_iterations: 20
map:
  window_half_size: 50.0
  recenter_distance: 25.0
priors:
  gravity_sigma: 0.002  # rad: IMU roll/pitch pin the roll that a circular tunnel leaves weak
  odometry_sigma_translation: 0.1  # m/s (1 cm per scan): wheel odometry holds the tunnel axis
  odometry_sigma_rotation: 0.05    # rad/s: ... and the yaw coupled to it in bends
lidars:                 # the three VLP-16 of the NeBula Husky (labels of rawlog_tools/nebula/husky.yaml
  expected: "lidar_top,lidar_front,lidar_rear"   # and locus-simulate --robot husky)
  health_timeout: 1.0
body_filter:            # the Husky box of the LOCUS 2.0 reference
  enabled: true
  min_x: -1.0
  max_x: 0.6
  min_y: -0.5
  max_y: 0.5
  min_z: -1.6
  max_z: 1.8
