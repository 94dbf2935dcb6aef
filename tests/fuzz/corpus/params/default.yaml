# locus-mrpt default parameters: work on every dataset in ../shared/data.
# Every key is optional (the built-in defaults are those of the LOCUS 2.0 paper/original code unless
# a comment says otherwise); unknown keys, wrong types and out-of-range values are errors.
threads: 1
motion_model: constant_velocity   # constant_velocity | none
min_points: 100                   # scans with fewer points after filtering are skipped

preprocess:
  min_range: 0.3        # m, measured from the sensor origin
  max_range: 120.0      # m
  voxel:                # adaptive voxel grid (paper step 4)
    n_desired: 3000     # points kept per scan
    initial_leaf: 0.25  # m
    min_leaf: 0.01
    max_leaf: 5.0
    adaptive: true
    gain: 0.5           # d' = d (N/N_desired)^gain; 1.0 = the paper's law (oscillates)
    max_passes: 2       # re-filter the same scan once if the count is off by > tolerance
    tolerance: 0.1
  normals:
    k: 20               # PCA neighbours (paper step 5)
    radius: 0.0         # 0 = pure kNN

body_filter:            # paper step 3: negative crop box (robot's own points), yaw about body z
  enabled: false
  min_x: -1.0
  min_y: -0.5
  min_z: -1.6
  max_x: 0.6
  max_y: 0.5
  max_z: 1.8
  yaw: 0.0

lidars:                 # paper step 2: multi-lidar merge with a timeout health monitor
  sync_tolerance: 0.05  # s: clouds within this of a cycle's first cloud are merged
  health_timeout: 1.0   # s of sensor time: a silent lidar is dropped, taken back when it resumes
  expected: ""          # comma-separated sensor labels (empty: discovered as they speak)

priors:                 # paper step 6: odometry > IMU > constant velocity > none
  use_odometry: true
  use_imu: true
  imu_yaw_only: false
  freshness: 0.4        # s: a source is healthy while its last message is younger than this
  max_extrapolation: 0.05

deskew:                 # motion-distortion correction for clouds with per-point time
  enabled: true
  bins: 256

scan_to_scan:           # paper step 7
  enabled: true
  residual: normal_gicp # normal_gicp | gicp | point_to_plane
  max_correspondence_distance: 1.0
  max_iterations: 20
  solver_iterations: 3
  transformation_epsilon: 1.0e-3
  covariance_epsilon: 1.0e-3
  robust_loss: none
  max_speed: 10.0       # m/s: faster steps are rejected (prior kept; the original's 1 m/scan at 10 Hz)
  max_angular_speed: 10.0  # rad/s
  gate_leaf_factor: 0.0 # gate = max(max_correspondence_distance, factor * leaf)

scan_to_map:            # paper step 8
  enabled: true
  residual: normal_gicp
  max_correspondence_distance: 0.5
  max_iterations: 20
  solver_iterations: 3
  transformation_epsilon: 1.0e-5
  covariance_epsilon: 1.0e-3
  robust_loss: none
  max_speed: 10.0
  max_angular_speed: 10.0
  gate_leaf_factor: 1.0 # map points are voxel centroids: gate at least one leaf

keyframes:              # paper step 9
  translation: 1.0
  rotation: 0.3

map:                    # paper step 10 (sliding window)
  type: double_buffered
  window_half_size: 50.0
  recenter_distance: 25.0
  voxel_leaf: 0.1
  deterministic: true

recovery:               # wrong-minimum detection + multi-hypothesis re-initialisation
  enabled: true
  min_inlier_ratio: 0.6
  relative_inlier_drop: 0.75
  yaw_step_deg: 15.0
  max_yaw_deg: 60.0
  try_identity: true
