#!/usr/bin/python3
"""Writes a small ROS1 bag of sensor_msgs/PointCloud2 from binary PCD scans, to try bag2rawlog and
the rest of the NeBula path without downloading a NeBula run (run with Debian's /usr/bin/python3,
package python3-rosbag).

  /usr/bin/python3 pcd_to_bag.py --out demo.bag [--topic /velodyne_points] [--frame velodyne]
      [--tf-static base_link velodyne X Y Z ROLL PITCH YAW] [--gt-out gt.bag] SCAN.pcd ...

Each PCD's binary records become the cloud's data unchanged (every PCD field becomes a PointField
at the same offset), so x y z intensity ring time fields pass through exactly. The header stamp
is the file name when it is an integer number of nanoseconds (as in the shared nebula_static
scans), else 10 Hz from 0 s. --tf-static writes one /tf_static transform (URDF rpy, radians);
--gt-out writes a nav_msgs/Odometry ground truth with the identity pose at every scan stamp (only
true for a sensor that did not move).
"""
import argparse
import math
import os
import sys

import genpy
import rosbag
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import PointCloud2, PointField
from tf2_msgs.msg import TFMessage

PCD_TYPES = {("F", 4): PointField.FLOAT32, ("F", 8): PointField.FLOAT64,
             ("U", 1): PointField.UINT8, ("U", 2): PointField.UINT16, ("U", 4): PointField.UINT32,
             ("I", 1): PointField.INT8, ("I", 2): PointField.INT16, ("I", 4): PointField.INT32}


def read_pcd(path):
    """(fields [(name, offset, datatype)], point_step, n, data bytes) of a DATA binary PCD."""
    with open(path, "rb") as f:
        blob = f.read()
    header, pos = {}, 0
    while True:
        end = blob.index(b"\n", pos)
        line = blob[pos:end].decode("ascii").strip()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *vals = line.split()
        header[key.upper()] = vals
        if key.upper() == "DATA":
            break
    if header["DATA"][0] != "binary":
        raise SystemExit(path + ": only DATA binary PCD files are supported")
    names, sizes, types = header["FIELDS"], header["SIZE"], header["TYPE"]
    counts = header.get("COUNT", ["1"] * len(names))
    fields, offset = [], 0
    for name, size, typ, count in zip(names, sizes, types, counts):
        key = (typ, int(size))
        if key not in PCD_TYPES:
            raise SystemExit(path + ": field " + name + " has an unsupported type " + typ + size)
        fields.append((name, offset, PCD_TYPES[key]))
        offset += int(size) * int(count)
    n = int(header["POINTS"][0])
    data = blob[pos:pos + n * offset]
    if len(data) != n * offset:
        raise SystemExit(path + ": truncated data")
    return fields, offset, n, data


def stamp_of(path, index):
    base = os.path.splitext(os.path.basename(path))[0]
    if base.isdigit():
        ns = int(base)
        return genpy.Time(ns // 1000000000, ns % 1000000000)
    return genpy.Time(index // 10, (index % 10) * 100000000)


def quat_from_rpy(r, p, y):
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--topic", default="/velodyne_points")
    ap.add_argument("--frame", default="velodyne")
    ap.add_argument("--tf-static", nargs=8, metavar=("PARENT", "CHILD", "X", "Y", "Z", "ROLL",
                                                     "PITCH", "YAW"))
    ap.add_argument("--gt-out")
    ap.add_argument("scans", nargs="+")
    a = ap.parse_args()
    stamps = []
    with rosbag.Bag(a.out, "w") as bag:
        for i, path in enumerate(sorted(a.scans)):
            fields, step, n, data = read_pcd(path)
            m = PointCloud2()
            m.header.stamp = stamp_of(path, i)
            m.header.frame_id = a.frame
            m.height, m.width, m.point_step, m.row_step = 1, n, step, n * step
            for name, off, dt in fields:
                pf = PointField()
                pf.name, pf.offset, pf.datatype, pf.count = name, off, dt, 1
                m.fields.append(pf)
            m.is_bigendian, m.is_dense = False, False
            m.data = data
            if i == 0 and a.tf_static:
                parent, child = a.tf_static[0], a.tf_static[1]
                x, y, z, r, p, yw = (float(v) for v in a.tf_static[2:])
                ts = TransformStamped()
                ts.header.stamp = m.header.stamp
                ts.header.frame_id, ts.child_frame_id = parent, child
                t = ts.transform.translation
                t.x, t.y, t.z = x, y, z
                q = ts.transform.rotation
                q.x, q.y, q.z, q.w = quat_from_rpy(r, p, yw)
                bag.write("/tf_static", TFMessage(transforms=[ts]), t=m.header.stamp)
            bag.write(a.topic, m, t=m.header.stamp)
            stamps.append(m.header.stamp)
    if a.gt_out:
        with rosbag.Bag(a.gt_out, "w") as bag:
            for s in stamps:
                o = Odometry()
                o.header.stamp, o.header.frame_id, o.child_frame_id = s, "map", "base_link"
                o.pose.pose.orientation.w = 1.0
                bag.write("/ground_truth/odom", o, t=s)
    print("%s: %d clouds on %s" % (a.out, len(stamps), a.topic))
    return 0


if __name__ == "__main__":
    sys.exit(main())
