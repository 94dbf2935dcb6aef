#!/usr/bin/python3
"""Writes small, real ROS1 bags for the bag2rawlog tests (run with Debian's /usr/bin/python3:
python3-rosbag, python3-sensor-msgs, python3-nav-msgs, python3-geometry-msgs, python3-tf2-msgs).

Every value follows a closed formula that tests/bag/bag_scenario.h reproduces exactly:
  T0 = 1600000000 s; robot namespace "husky4".
  lidar_top.bag : /tf_static (Husky extrinsics), /husky4/velodyne_points (10 Hz, 64 points,
                  x y z intensity ring time, float32 relative time), /husky4/velodyne_packets
                  (velodyne_msgs/VelodyneScan, 2 packets per scan)
  lidar_fr.bag  : /husky4/velodyne_front/velodyne_points (organised 5x10, float intensity, one NaN),
                  /husky4/velodyne_rear/velodyne_points (big-endian, float64 xyz, uint16 intensity
                  and ring, uint32 t in ns), /husky4/broken_points (a valid cloud, then one
                  with truncated data)
  imu_odom.bag  : /husky4/vn100/imu_wori_wcov (100 Hz), /husky4/hero/wio_ekf/odom (50 Hz),
                  /husky4/chatter (std_msgs/String, not converted)
  gt.bag        : /husky4/ground_truth/odom (nav_msgs/Odometry, 10 Hz) starting at the fiducial
                  pose FID = (10, 20, 1, yaw 0.5)
Bag record time = header stamp + a per-topic latency, so record order differs from sensor order.
"""
import math
import struct
import sys

import genpy
import genpy.dynamic
import rosbag
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, PointCloud2, PointField
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

T0 = 1600000000
NS = "husky4"

# Husky extrinsics (LOCUS reference): parent, child, xyz, rpy
HUSKY_TF = [
    ("base_link", "arch", (0.114, 0.0, 0.225), (0.0, 0.0, 0.0)),
    ("arch", "velodyne", (0.038, 0.0, 0.405), (0.0, -0.005, 0.783)),
    ("arch", "velodyne_front", (0.138, -0.01, 0.285), (0.0, 0.445, -0.005)),
    ("arch", "velodyne_rear", (-0.47, 0.0, 0.21), (0.0, 0.428, 3.156)),
    ("base_link", "vn100", (0.19, 0.0, 0.149), (0.0, -1.5708, 3.1416)),
]


def stamp(ns_total):
    return genpy.Time(ns_total // 1000000000, ns_total % 1000000000)


def t_ns(k_tenths=0, extra_ns=0):
    return T0 * 1000000000 + k_tenths * 100000000 + extra_ns


def quat_from_rpy(r, p, y):
    """q = qz(yaw) * qy(pitch) * qx(roll) -> (x, y, z, w)."""
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def field(name, offset, datatype):
    f = PointField()
    f.name, f.offset, f.datatype, f.count = name, offset, datatype, 1
    return f


def cloud_top(k):
    n = 64
    m = PointCloud2()
    m.header.stamp = stamp(t_ns(k))
    m.header.frame_id = NS + "/velodyne"
    m.height, m.width, m.point_step = 1, n, 32
    m.row_step = m.point_step * n
    m.fields = [field("x", 0, PointField.FLOAT32), field("y", 4, PointField.FLOAT32),
                field("z", 8, PointField.FLOAT32), field("intensity", 16, PointField.FLOAT32),
                field("ring", 20, PointField.UINT16), field("time", 24, PointField.FLOAT32)]
    m.is_bigendian, m.is_dense = False, True
    data = bytearray()
    for j in range(n):
        data += struct.pack("<fff4xfH2xf4x", k + 0.25 * j, 0.5 * j - 8.0, 0.125 * (j % 8),
                            float(j % 200), j % 16, j * 1.5e-3)
    m.data = bytes(data)
    return m


def cloud_front(k):
    m = PointCloud2()
    m.header.stamp = stamp(t_ns(k, 20000000))
    m.header.frame_id = NS + "/velodyne_front"
    m.height, m.width, m.point_step = 5, 10, 16
    m.row_step = m.point_step * m.width
    m.fields = [field("x", 0, PointField.FLOAT32), field("y", 4, PointField.FLOAT32),
                field("z", 8, PointField.FLOAT32), field("intensity", 12, PointField.FLOAT32)]
    m.is_bigendian, m.is_dense = False, False
    data = bytearray()
    for j in range(50):
        x = float("nan") if j == 7 else 2.0 + 0.125 * j
        data += struct.pack("<ffff", x, -1.0 - k, 0.25 * j, 0.5 + 0.25 * j)
    m.data = bytes(data)
    return m


def cloud_rear(k):
    n = 40
    m = PointCloud2()
    m.header.stamp = stamp(t_ns(k, 40000000))
    m.header.frame_id = NS + "/velodyne_rear"
    m.height, m.width, m.point_step = 1, n, 32
    m.row_step = m.point_step * n
    m.fields = [field("x", 0, PointField.FLOAT64), field("y", 8, PointField.FLOAT64),
                field("z", 16, PointField.FLOAT64), field("intensity", 24, PointField.UINT16),
                field("ring", 26, PointField.UINT16), field("t", 28, PointField.UINT32)]
    m.is_bigendian, m.is_dense = True, True
    data = bytearray()
    for j in range(n):
        data += struct.pack(">dddHHI", -1.0 - k - 0.5 * j, 0.25 * j, -0.75, 3 * j, j % 16,
                            j * 25000)
    m.data = bytes(data)
    return m


def velodyne_scan_class():
    text = ("Header header\nVelodynePacket[] packets\n" + "=" * 80 +
            "\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n" + "=" * 80 +
            "\nMSG: velodyne_msgs/VelodynePacket\ntime stamp\nuint8[1206] data\n")
    classes = genpy.dynamic.generate_dynamic("velodyne_msgs/VelodyneScan", text)
    return classes["velodyne_msgs/VelodyneScan"], classes["velodyne_msgs/VelodynePacket"]


def imu_msg(i):
    m = Imu()
    m.header.stamp = stamp(t_ns(0, i * 10000000))
    m.header.frame_id = NS + "/vn100"
    qx, qy, qz, qw = quat_from_rpy(0.0, 0.0, 0.01 * i)
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = qx, qy, qz, qw
    m.orientation_covariance = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]
    if i == 5:
        m.orientation_covariance = [-1.0, 0, 0, 0, 0, 0, 0, 0, 0]  # no orientation
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = 0.1, -0.2, 1.0 + 0.001 * i
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = 0.5, -0.25, 9.81
    return m


def ros_cov(r, c):
    return 0.001 * (r + 1) * (c + 1) + (0.01 * (r + 1) if r == c else 0.0)


def odom_msg(i):
    m = Odometry()
    m.header.stamp = stamp(t_ns(0, i * 20000000))
    m.header.frame_id = NS + "/odom"
    m.child_frame_id = NS + "/base_link"
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = 0.1 * i, 0.05 * i, 0.01
    qx, qy, qz, qw = quat_from_rpy(0.01, -0.02, 0.02 * i)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    m.pose.covariance = [ros_cov(r, c) for r in range(6) for c in range(6)]
    m.twist.twist.linear.x = 5.0
    return m


def gt_msg(k):
    """T = FID * Motion_k, FID = (10, 20, 1, yaw 0.5), Motion_k = (0.1 k, 0, 0, yaw 0.01 k)."""
    fx, fy, fz, fyaw = 10.0, 20.0, 1.0, 0.5
    mx, myaw = 0.1 * k, 0.01 * k
    m = Odometry()
    m.header.stamp = stamp(t_ns(k))
    m.header.frame_id = "world"
    m.child_frame_id = NS + "/base_link"
    m.pose.pose.position.x = fx + math.cos(fyaw) * mx
    m.pose.pose.position.y = fy + math.sin(fyaw) * mx
    m.pose.pose.position.z = fz
    qx, qy, qz, qw = quat_from_rpy(0.0, 0.0, fyaw + myaw)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    return m


def main(out):
    scan_cls, packet_cls = velodyne_scan_class()
    with rosbag.Bag(out + "/lidar_top.bag", "w") as b:
        tfm = TFMessage()
        for parent, child, xyz, rpy in HUSKY_TF:
            ts = TransformStamped()
            ts.header.stamp = stamp(t_ns())
            ts.header.frame_id = NS + "/" + parent
            ts.child_frame_id = NS + "/" + child
            ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z = xyz
            q = quat_from_rpy(*rpy)
            r = ts.transform.rotation
            r.x, r.y, r.z, r.w = q
            tfm.transforms.append(ts)
        b.write("/tf_static", tfm, t=stamp(t_ns()))
        for k in range(10):
            c = cloud_top(k)
            b.write("/" + NS + "/velodyne_points", c, t=stamp(t_ns(k, 80000000)))
            s = scan_cls()
            s.header.stamp = stamp(t_ns(k, 5000000))
            s.header.frame_id = NS + "/velodyne"
            for p in range(2):
                pk = packet_cls()
                pk.stamp = stamp(t_ns(k, 5000000 + p * 1000000))
                pk.data = bytes((k * 7 + p * 3 + i) % 256 for i in range(1206))
                s.packets.append(pk)
            b.write("/" + NS + "/velodyne_packets", s, t=stamp(t_ns(k, 60000000)))
    with rosbag.Bag(out + "/lidar_fr.bag", "w") as b:
        for k in range(10):
            b.write("/" + NS + "/velodyne_front/velodyne_points", cloud_front(k),
                    t=stamp(t_ns(k, 70000000)))
            b.write("/" + NS + "/velodyne_rear/velodyne_points", cloud_rear(k),
                    t=stamp(t_ns(k, 70000000)))
        # /husky4/broken_points: one valid cloud, then one whose data is shorter than its layout.
        good, bad = cloud_front(0), cloud_front(1)
        bad.data = bad.data[:100]
        b.write("/" + NS + "/broken_points", good, t=stamp(t_ns(0, 90000000)))
        b.write("/" + NS + "/broken_points", bad, t=stamp(t_ns(1, 90000000)))
    with rosbag.Bag(out + "/imu_odom.bag", "w") as b:
        for i in range(100):
            b.write("/" + NS + "/vn100/imu_wori_wcov", imu_msg(i), t=stamp(t_ns(0, i * 10000000 + 2000000)))
            if i % 2 == 0:
                b.write("/" + NS + "/hero/wio_ekf/odom", odom_msg(i // 2),
                        t=stamp(t_ns(0, i * 10000000 + 4000000)))
        b.write("/" + NS + "/chatter", String(data="not converted"), t=stamp(t_ns()))
    with rosbag.Bag(out + "/gt.bag", "w") as b:
        for k in range(20):
            b.write("/" + NS + "/ground_truth/odom", gt_msg(k), t=stamp(t_ns(k)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
