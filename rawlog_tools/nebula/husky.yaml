# bag2rawlog config: NeBula odometry dataset, Husky (3 x VLP-16, VN-100 IMU, wheel-inertial odometry).
#   bag2rawlog --config rawlog_tools/nebula/husky.yaml --namespace husky4 --out run.rawlog rosbag/*.bag
# Relative topic and frame names get the robot namespace ('husky4' below or --namespace), as in ROS:
# 'velodyne_points' -> '/husky4/velodyne_points', 'arch' -> 'husky4/arch'. Datasets recorded without a
# namespace (LOCUS "LOG_VERSION 1") need --namespace "".
namespace: husky4
body_frame: base_link        # odometry is computed for this frame; every sensorPose is relative to it
use_tf_static: true          # frames below override /tf_static entries of the same child frame
reorder_window: 0.5          # s: the output is sorted by sensor time within this window

# Static extrinsics (parent -> child; metres, radians, URDF rpy = CPose3D(x, y, z, yaw, pitch, roll)).
# Values: LOCUS 2.0 reference (NeBula-Autonomy/LOCUS sensor_description: husky4_sensors.yaml and the
# URDF). Per-dataset values ship in each dataset's "extra" folder (husky<N>_sensors.yaml): copy them
# here when they differ.
frames:
  arch:                      # URDF joint top_plate_link_to_arch
    parent: base_link
    x: 0.114
    z: 0.225
  velodyne_base_link:        # top lidar mount (husky4_sensors.yaml 'velodyne')
    parent: arch
    x: 0.038
    z: 0.405
    pitch: -0.005
    yaw: 0.783
  velodyne:                  # VLP-16 URDF: the scan frame is 0.0377 m above the mount
    parent: velodyne_base_link
    z: 0.0377
  velodyne_front_base_link:  # front lidar, pitched ~25 deg down
    parent: arch
    x: 0.138
    y: -0.01
    z: 0.285
    pitch: 0.445
    yaw: -0.005
  velodyne_front:
    parent: velodyne_front_base_link
    z: 0.0377
  velodyne_rear_base_link:   # rear lidar, turned backwards and pitched ~25 deg
    parent: arch
    x: -0.47
    z: 0.21
    pitch: 0.428
    yaw: 3.156
  velodyne_rear:
    parent: velodyne_rear_base_link
    z: 0.0377
  vn100:                     # husky4_sensors.yaml 'vn100' (UNVERIFIED: check your imu frame_id)
    parent: arch
    y: 0.147
    z: 0.165
    yaw: 1.5707963268

sensors:
  lidar_top:
    topic: velodyne_points
    type: pointcloud
    frame: velodyne          # used instead of header.frame_id (robust to missing namespaces)
  lidar_front:
    topic: velodyne_front/velodyne_points
    type: pointcloud
    frame: velodyne_front
    required: false          # some runs log only two lidars
  lidar_rear:
    topic: velodyne_rear/velodyne_points
    type: pointcloud
    frame: velodyne_rear
    required: false
  imu:
    topic: vn100/imu_wori_wcov
    type: imu
    frame: vn100
    required: false
  wio_odom:                  # wheel-inertial odometry (the LOCUS Husky prior)
    topic: hero/wio_ekf/odom
    type: odometry
    frame: base_link         # LOCUS assumes every odometry input is of base_link
    required: false
  wheel_odom:
    topic: wheel_odom
    type: odometry
    frame: base_link
    required: false
