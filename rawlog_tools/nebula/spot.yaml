# bag2rawlog config: NeBula odometry dataset, Spot (1 x VLP-16, VN-100 IMU, kinematic and visual
# odometry).
#   bag2rawlog --config rawlog_tools/nebula/spot.yaml --namespace spot1 --out run.rawlog rosbag/*.bag
# Relative topic and frame names get the robot namespace ('spot1' below or --namespace).
namespace: spot1
body_frame: base_link
use_tf_static: true
reorder_window: 0.5

# Static extrinsics (parent -> child; metres, radians, URDF rpy).
frames:
  velodyne:                  # LOCUS 2.0 reference: Spot lidar in base_link
    parent: base_link
    x: 0.290
    z: 0.343
    yaw: -0.037
  velodyne_base_link:        # VLP-16 URDF: the mount is 0.0377 m below the scan frame
    parent: velodyne
    z: -0.0377
  vn100:                     # spot1_sensors.yaml 'vn100' (UNVERIFIED: check your imu frame_id)
    parent: velodyne_base_link
    x: -0.064254
    z: -0.00635

sensors:
  lidar:
    topic: velodyne_points
    type: pointcloud
    frame: velodyne
  imu:
    topic: vn100/imu_wori_wcov
    type: imu
    frame: vn100
    required: false
  kinematic_odom:            # Spot's leg odometry (the LOCUS Spot prior)
    topic: kinematic_odom
    type: odometry
    frame: base_link
    required: false
  visual_odom:
    topic: visual_odom
    type: odometry
    frame: base_link
    required: false
