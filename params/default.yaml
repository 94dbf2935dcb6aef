# locus-mrpt default parameters: work on every dataset in ../shared/data.
# Every key is optional (the built-in defaults are those of the LOCUS 2.0 paper/original code unless
# a comment says otherwise); unknown keys, wrong types and out-of-range values are errors.
threads: 1
motion_model: constant_velocity   # constant_velocity | none
min_points: 100                   # scans with fewer points after filtering are skipped
planar: auto                      # SE(2) registration (x, y, yaw): auto = for 2D lasers | true | false

preprocess:
  min_range: 0.3        # m, measured from the sensor origin
  max_range: 120.0      # m
  laser_2d_aperture_deg: 0  # > 0: field of view of 2D range scans instead of the recorded one
  voxel:                # adaptive voxel grid (paper step 4)
    n_desired: 3000     # points kept per scan
    initial_leaf: 0.25  # m
    min_leaf: 0.01
    max_leaf: 5.0
    adaptive: true
    gain: 0.5           # d' = d (N/N_desired)^gain; 1.0 = the paper's law (oscillates)
    max_passes: 8       # re-filter the same scan (up to 7 more times) while the count is off by > tolerance
    tolerance: 0.1
  normals:
    k: 20               # PCA neighbours (paper step 5)
    # k_2d: k for 2D range scans (planar mode; one point per beam along curves): k = 20 spans 11 %
    # of a 180-beam scan, rounds corners and tilts grazing walls' normals, and the estimate
    # sticks in corridors. 4: the 2D protocol (scripts/protocol_2d.sh, issue-16 note, session
    # 18; Radish intel/aces, 6 starts, with and without odometry, k 3-12): lost translation in
    # sticking windows without odometry 36/31 m (k 8) -> 10/3 m (k 4), k 3 ~ k 4, k 12 74/69 m;
    # again with the recovery veto: k 3 / 4 / 5 / 6 -> 10/7, 7/3, 19/7, 26/19 m.
    k_2d: 4
    radius: 0.0         # 0 = pure kNN
    # tilt_variance: also each normal's angular variance from its own neighbourhood's noise
    # (PCA perturbation: l_j l3 / (m (l_j - l3)^2), j = 1, 2); a neighbourhood on one lidar ring
    # (collinear) gets an unknown normal. Used by the stages' normal_tilt (on in scan_to_map).
    tilt_variance: true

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
  max_extrapolation: 0.05  # s past a source's newest sample (plus, for a de-skewed scan, the half
                           # sweep from its stamp to its reference: that odometry may come after it)
  gravity_sigma: 0.0    # rad, scan-to-submap roll/pitch prior from the IMU orientation (0 = off)
  # MAP registration: the predicted motion is a soft Gaussian prior of both stages; the
  # scan-to-submap result must pass an innovation test against it (99.9 % chi-square), else an
  # odometry/IMU prior is replaced by constant velocity (stats: prior_rejected) or recovery runs.
  motion_prior: true
  hold_unobserved: true   # where the surfaces observe the pose less than the prior, the prior holds
  odometry_sigma_translation: 0.1   # m per s of prediction (1 cm per scan at 10 Hz)
  odometry_sigma_rotation: 0.2      # rad per s (wheel-encoder yaw drifts: 0.05 broke the ACES loop)
  imu_sigma_rotation: 0.02          # rad per s
  acceleration_sigma: 0.5           # m/s^2: constant velocity sigma = dt^2 sqrt(a^2 + a_rms^2),
  angular_acceleration_sigma: 0.5   # rad/s^2   a_rms from the model's last deviation_window steps
  deviation_window: 20
  # odometry_scale_window: > 0 (m of odometry travel): the odometry prediction is scaled by
  # k = registered / odometry travel over that window (wheel slip, wrong wheel radius); steps in
  # featureless stretches echo the prediction and leave k unchanged. 0 = the odometry as reported.
  # 20 with map.refine_normals (500 m protocol, issue-14 note, session 14): wheel tunnels
  # 0.52-0.96 -> 0.25-0.77 % APE max. Without it (session 10) it was worse at 500 m: the lidar's
  # own along-axis drag, which refine_normals removes, biased k.
  odometry_scale_window: 20.0
  # tracking_velocity: true makes the constant-velocity memory an alpha-beta filter whose gains
  # come from the posterior vs prior covariance (lidar share alpha, beta = alpha^2/(2-alpha)):
  # weakly observed directions stop integrating per-scan pulls. false: the last registered step.
  # On with scan_to_map.normal_tilt: protocol 2026-12-23, 500 m pure-lidar tunnels 6.2/4.6/1.8/3.7
  # -> 2.9/2.5/1.1/1.7 % of distance (issue-14 note, session 10).
  tracking_velocity: true

degeneracy:             # solution remapping (weak translation directions keep the prior's motion):
  enabled: false        # off: the MAP motion prior does this smoothly (protocol: better without)
  condition_threshold: 10.0   # weak: lambda < lambda_max / this (real urban/indoor data: <= 5.3)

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
  # adaptive gate: gate(a)^2 = (k sigma_t)^2 + (k sigma_r |a|)^2 from the prediction's sigmas, at
  # least floor_leaves leaves, capped by the gate above. Off: protocol 2026-12-22 (issue 14 note):
  # capped it changes little; uncapped it fixes 3 of 4 tunnel wheel rows but breaks 1 Hz BALM.
  adaptive_gate: false
  adaptive_gate_sigmas: 3.0
  adaptive_gate_floor_leaves: 2.0
  adaptive_gate_capped: true
  # robust_scale_from_residuals: true makes the kernel scale robust_scale x the median-based
  # residual sigma. Not for odometry: it freezes pure-lidar runs (protocol, issue 14 note).
  robust_scale_from_residuals: false
  # normal_tilt (needs preprocess.normals.tilt_variance): widen each covariance along its
  # normal by tilt x |offset|^2, the most a normal that far off can move its plane's distance.
  # Off here, on in scan_to_map (the stage chosen in session 8 on BALM every 2nd scan).
  normal_tilt: false
  # stop_on_cycle: end an iteration that came back to an earlier pose and correspondence set
  # (a cycle that would run to max_iterations) at the mean of the cycle's poses. On (issue-14
  # note, session 12): on the 500 m protocol the capped (~30 ms) alignments are gone (worst-row
  # cpu max/median 8.99/8.71 -> 1.85/1.71) and accuracy moves both ways within the runs' own
  # path dependence (23 rows within target either way; largest changes: cave s203 lidar 0.173 ->
  # 0.091 %, tunnel s101 wheel 0.717 -> 0.756 %). 2D Radish (params/radish_2d.yaml, 10 starts
  # each): map cells at 0.1 m within one standard error but for ACES without odometry (+2.5 %).
  stop_on_cycle: true
  # normal_distance_only (normal_gicp): keep only each pair's distance along the target normal,
  # whitened by its variance n^T S n under both covariances; GICP's in-plane offsets of nearest-
  # neighbour pairs drag the pose towards the map's samples (along a tunnel, backwards). Off:
  # in scan_to_map on the 500 m protocol (issue-14 note, session 12) pure-lidar tunnels 0.73-0.95x
  # the APE max (s202 3.37 -> 2.45 %), but the wheel tunnels 0.91-1.63x (the drag had been
  # cancelling part of the wheels' +0.7 % slip) and caves / urban both ways.
  normal_distance_only: false

scan_to_map:            # paper step 8
  enabled: true
  residual: normal_gicp
  max_correspondence_distance: 0.5
  max_iterations: 20
  solver_iterations: 3
  transformation_epsilon: 1.0e-4  # step in m/rad (the original's 1e-5 is PCL's squared change)
  covariance_epsilon: 1.0e-3
  robust_loss: none
  max_speed: 10.0
  max_angular_speed: 10.0
  gate_leaf_factor: 1.0 # map points are voxel centroids: gate at least one leaf
  adaptive_gate: false  # as in scan_to_scan
  adaptive_gate_sigmas: 3.0
  adaptive_gate_floor_leaves: 2.0
  adaptive_gate_capped: true
  robust_scale_from_residuals: false
  # on (protocol at 500 m, issue-14 note, session 10): pure-lidar tunnels 1.7-2.6x less drift,
  # caves 0.08-0.20 %; but the wheel-odometry tunnels follow the wheels' 1 % slip a little more
  # (0.72/0.46/0.79/0.82 -> 0.75/0.52/0.92/0.72 %) and urban seed 103 drifts more in z
  # (0.28 -> 0.55 % pure lidar): the widening is isotropic (see the note).
  normal_tilt: true
  stop_on_cycle: true  # as in scan_to_scan
  normal_distance_only: false  # as in scan_to_scan

keyframes:              # paper step 9
  translation: 1.0
  rotation: 0.3

map:                    # paper step 10 (sliding window)
  type: double_buffered # double_buffered (paper "mto") | ikd_tree | voxel_hash
  window_half_size: 50.0
  recenter_distance: 25.0
  voxel_leaf: 0.1
  deterministic: true   # double_buffered: wait for rebuilds -> bit-identical runs
  # deterministic_lag (double_buffered, deterministic): a keyframe made for the distance is
  # registered against from 1 + lag scans after it on (its rebuild has lag + 1 scan periods
  # before a scan waits); one made for a turn (keyframes.rotation) from the next scan on.
  # 1 (issue-14 note, session 15; tuning rows): tunnel s1 pure lidar max/median ms_total
  # 5.87 -> 2.18 and APE max 0.60 -> 0.47 %, cave s1 wheel 6.33 -> 1.72. Every keyframe late
  # (no turn rule) broke BALM every 2nd scan: 0.043 -> 6.0 m.
  deterministic_lag: 1
  kd_leaf_max_size: 10  # double_buffered
  ikd_delete_ratio: 0.5 # ikd_tree (alpha_del)
  ikd_balance_ratio: 0.6  # ikd_tree (alpha_bal)
  # ikd_tree: subtrees of at least this many live points are rebuilt on a worker thread (the
  # ikd-tree paper's parallel rebuild), put in place at the next map modification; 0 = every
  # rebuild on the odometry's thread. Trajectories do not depend on the worker's timing.
  ikd_background_rebuild_size: 1500
  # refine_normals (double_buffered): the normals of the added points, and after the snapshot is
  # served those of their preprocess.normals.k nearest map points, are estimated again from the
  # map's own neighbourhoods; a new estimate is kept only where it is better determined (smaller
  # tilt variance) and more local (smaller neighbourhood radius) than the scan's. A point first
  # seen far away has a normal tilted towards the sensor, which pulls every pose back towards the
  # last keyframe. On (500 m protocol, issue-14 note, session 14): pure-lidar tunnels
  # 1.06-3.37 -> 0.45-0.76 % APE max, caves 0.02-0.18 %, static and BALM unchanged; but urban s1
  # 0.24 -> 0.29 % and the udacity data2 loop 0.038 -> 0.061 % (N_desired 2900-3200: mean
  # 0.041 -> 0.055 %, the row's own spread 0.024-0.058 %). double_buffered only: set it false
  # with another map.type (an error otherwise).
  refine_normals: true
  # refine_budget (with refine_normals): at most this many map points re-estimated around each
  # keyframe per point it adds, those whose normal came from the widest neighbourhood (relative
  # to the map's there) first; 0 = no cap. 1 (issue-14 note, session 16; tuning rows): where
  # every scan is a keyframe (BALM) the map thread's refinement went 27-41 -> ~8 ms per keyframe
  # and the scans stopped waiting for it (every 2nd scan max/median ms_total 4.7-6.1 -> 2.3-2.8);
  # udacity loops 0.080 / 0.064 -> 0.067 / 0.045 %, simulator tuning rows within noise
  # (tunnel s1 pure lidar 0.465 -> 0.570 %, urban s1 0.342 -> 0.246 %). 2: much the same.
  refine_budget: 1
  voxel_size: 1.0       # voxel_hash
  voxel_max_points: 20  # voxel_hash

recovery:               # a failed / implausible / inconsistent (innovation) result: re-initialisation
  enabled: true
  min_inlier_ratio: 0.6       # extra trigger (0 = off): inlier ratio below this
  relative_inlier_drop: 0.75  # extra trigger (0 = off): below this fraction of the recent median
  on_unconverged: false       # extra trigger: scan-to-submap ended at max_iterations unconverged
  score_points: 256           # each hypothesis is refined and scored on this many points of the scan
  hypothesis_iterations: 3    # GICP iterations per hypothesis (on those points)
  # converged_hypotheses: the best this many (by the score after hypothesis_iterations) converge on
  # the subset; the lowest cost at its minimum is registered with the whole scan (1: the best by
  # the score, as before). Session 21 (issue-14 note), with on_unconverged true and 2: BALM every
  # 3rd scan phase 2 0.28 -> 0.042 m (passes), every 2nd / reversed / starts unchanged, but the
  # held-out every 4th scan phases 0/2/3 0.73/0.49/5.25 -> 0.63/0.70/5.56 m and the BALM starts'
  # max/median ms_total 2.95 -> 3.02 (3 also; with scan_to_map.max_iterations 12 the latency holds,
  # 2.95, and the held-out rows get worse still: 0.80/0.87/6.09 m). Both stay off.
  # Session 25 (issue-14 note): the ranking after hypothesis_iterations is what fails on the
  # catastrophic rows. Converging every hypothesis (11) fixes BALM every 3rd scan phase 0
  # 7.35 -> 0.29 m and every 4th phase 3 5.25 -> 0.65 m, but the scans that recover then take
  # 3.5-4.1x the median. With scan_to_map.max_iterations 10 and yaw_step_deg 30 the latency holds
  # (<= 2.98x, 10 of 15 BALM rows pass against 9), but the held-out every 4th phases 0 / 2 get
  # worse (0.73 / 0.49 -> 0.80 / 0.83 m), and so do the 2D runs without odometry (radish_2d.yaml
  # inherits this file): lost translation 6.6 -> 15.3 m on intel, 0.9 -> 5.5 m on aces.
  converged_hypotheses: 1
  yaw_step_deg: 15.0
  max_yaw_deg: 60.0
  try_identity: true
