#!/usr/bin/env python3
"""rostest: the three front-end nodelets chained in one manager (frontend_chain.test).

One hand-made sweep in the lidar frame (1.73 m above base_link), points labelled by what they are:
flat ground (1), a post standing on the road (1001), a post on the road as the map sees it only
through the transform (1002), a post that the transform moves off the road (1003), a point of the
ego vehicle's body (1004). The drivable area is a 10 m wide strip |y| <= 5 in `map`; map ->
base_link is a 3 m shift in -y, published only after the sweep. Expected out of points_roi:
all of 1001 and 1002, none of the rest (ground at most 1 %, it is removed by zone_pca). The
ground stage's ground_grid of the sweep holds the ground's height (-1.73 m in the lidar frame);
the clustering stage, with use_ground_grid, reports post 1001 (points 0.3-1.4 m above the ground)
as a box from the ground up: 1.4 m tall, its bottom at -1.73 m.
"""
import struct
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from lidar_tracking.msg import DetectedObjectArray, GroundGrid
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointCloud2, PointField

H = 1.73
FIELDS = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
          PointField("z", 8, PointField.FLOAT32, 1), PointField("intensity", 12, PointField.FLOAT32, 1),
          PointField("label", 16, PointField.UINT32, 1)]


def post(x, y, label):
    """A 0.6 m square post from 0.3 m to 1.5 m above the ground (sensor frame)."""
    pts = [(x + dx, y + dy, z - H) for z in np.arange(0.3, 1.5, 0.1) for dx in np.arange(-0.3, 0.31, 0.1)
           for dy in (-0.3, 0.3)]
    return [(p[0], p[1], p[2], label) for p in pts]


def make_cloud(stamp):
    pts = []
    for r in np.arange(3.0, 30.0, 0.5):
        for a in np.arange(0.0, 2 * np.pi, 0.02):
            pts.append((r * np.cos(a), r * np.sin(a), -H, 1))
    pts += post(10.0, 0.0, 1001)    # map y -3: on the road
    pts += post(12.0, 7.0, 1002)    # map y 4: on the road only through the transform
    pts += post(14.0, -4.0, 1003)   # map y -7: off the road only through the transform
    pts += [(1.2, 0.5, -1.0, 1004), (-1.5, -0.6, -0.2, 1004)]  # ego body (base z 0.73, 1.53)
    buf = b"".join(struct.pack("<ffffI", x, y, z, 0.0, l) for x, y, z, l in pts)
    m = PointCloud2()
    m.header.stamp, m.header.frame_id = stamp, "lidar"
    m.height, m.width, m.fields, m.is_bigendian = 1, len(pts), FIELDS, False
    m.point_step, m.row_step, m.data, m.is_dense = 20, 20 * len(pts), buf, True
    return m, np.array([p[3] for p in pts])


def transform(parent, child, stamp, x, y, z):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    t.transform.rotation.w = 1.0
    return t


class FrontendChain(unittest.TestCase):
    def test_chain_with_late_transform(self):
        got, cv = [], threading.Condition()

        def on_roi(msg):
            with cv:
                got.append(msg)
                cv.notify_all()
        rospy.Subscriber("/ft/points_roi", PointCloud2, on_roi)
        grids, detections = [], []

        def on_grid(msg):
            with cv:
                grids.append(msg)
                cv.notify_all()

        def on_detections(msg):
            with cv:
                detections.append(msg)
                cv.notify_all()
        rospy.Subscriber("/ft/ground_grid", GroundGrid, on_grid)
        rospy.Subscriber("/ft/detections", DetectedObjectArray, on_detections)
        grid = OccupancyGrid()
        grid.header.frame_id = "map"
        grid.info.resolution, grid.info.width, grid.info.height = 1.0, 100, 100
        grid.info.origin.position.x, grid.info.origin.position.y = -50.0, -50.0
        grid.info.origin.orientation.w = 1.0
        rows = np.full((100, 100), 100, dtype=np.int8)
        rows[45:55, :] = 0  # map y in [-5, 5)
        grid.data = rows.ravel().tolist()
        map_pub = rospy.Publisher("/ft_map", OccupancyGrid, queue_size=1, latch=True)
        map_pub.publish(grid)
        static = tf2_ros.StaticTransformBroadcaster()
        static.sendTransform(transform("base_link", "lidar", rospy.Time(0), 0.0, 0.0, H))
        cloud_pub = rospy.Publisher("/ft_input", PointCloud2, queue_size=1)
        tf = tf2_ros.TransformBroadcaster()
        deadline = time.time() + 20
        while cloud_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(2.0)  # the ROI stage receives the latched map and the static transform
        stamp = rospy.Time.now()
        msg, labels = make_cloud(stamp)
        cloud_pub.publish(msg)
        time.sleep(0.5)  # the sweep is waiting in the ROI stage now
        with cv:
            self.assertEqual(len(got), 0, "the ROI stage published before its transform existed")
        for dt in (-0.1, 0.0, 0.1):
            tf.sendTransform(transform("map", "base_link", stamp + rospy.Duration(dt), 0.0, -3.0, 0.0))
        with cv:
            cv.wait_for(lambda: got, timeout=10.0)
            self.assertTrue(got, "no points_roi output")
            out = got[0]
        n = out.width * out.height
        off = {f.name: f.offset for f in out.fields}
        raw = np.frombuffer(out.data, dtype=np.uint8).reshape(n, out.point_step)
        lab = raw[:, off["label"]:off["label"] + 4].copy().view("<u4").reshape(-1)
        for k in (1001, 1002):
            self.assertEqual(int((lab == k).sum()), int((labels == k).sum()), "post %d not kept whole" % k)
        for k in (1003, 1004):
            self.assertEqual(int((lab == k).sum()), 0, "points %d should be gone" % k)
        self.assertLessEqual(int((lab == 1).sum()), int((labels == 1).sum()) // 100, "ground left in the output")

        with cv:
            cv.wait_for(lambda: grids and detections, timeout=10.0)
            self.assertTrue(grids, "no ground_grid")
            self.assertTrue(detections, "no detections")
            g, dets = grids[0], detections[0]
        self.assertEqual(g.header.stamp, out.header.stamp)  # the sweep's, as PCL keeps it (microseconds)
        self.assertEqual(g.header.frame_id, "lidar")
        self.assertEqual(len(g.heights), g.width * g.height)
        h = np.array(g.heights).reshape(g.height, g.width)
        ix, iy = int((5.0 - g.origin_x) // g.resolution), int((0.0 - g.origin_y) // g.resolution)
        self.assertAlmostEqual(float(h[iy, ix]), -H, delta=0.02)
        self.assertEqual(dets.header.stamp, out.header.stamp)
        post_box = [o for o in dets.objects if abs(o.pose.position.x - 10.0) < 0.5 and abs(o.pose.position.y) < 0.5]
        self.assertTrue(post_box, "post 1001 not detected")  # its two faces, 0.6 m apart, are two clusters
        for o in post_box:
            self.assertAlmostEqual(o.dimensions.z, 1.4, delta=0.05)  # 1.1 by its points alone
            self.assertAlmostEqual(o.pose.position.z, -H + 0.7, delta=0.05)


if __name__ == "__main__":
    rospy.init_node("test_frontend_chain")
    rostest.rosrun("lidar_tracking", "frontend_chain", FrontendChain)
