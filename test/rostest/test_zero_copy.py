#!/usr/bin/env python3
"""rostest: clouds between nodelets in one manager travel by pointer, and a subscriber in
another process still gets a correct serialised copy.

ZeroCopyProbeNodelet, loaded into the pipeline's manager, reports for every sweep whether the
object it received downstream of a pass-through stage is the very object (same address) the
upstream stage published, with the point count and the sum of x. This process subscribes to the
same downstream topic as a PointCloud2 and checks its copy against those numbers.
"""
import re
import struct
import sys
import threading
import unittest

import rospy
import rostest
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String


class ZeroCopy(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.reports = {}
        self.copies = {}
        rospy.Subscriber('/lidar_tracking/zero_copy_report', String, self.on_report, queue_size=1000)
        rospy.Subscriber('/lidar_tracking/points_roi', PointCloud2, self.on_cloud, queue_size=1000)

    def on_report(self, msg):
        m = re.match(r'(\w+) stamp=(\d+) same=(\d) points=(\d+) xsum=(\S+)', msg.data)
        with self.lock:
            self.reports[int(m.group(2))] = (int(m.group(3)), int(m.group(4)), float(m.group(5)))

    def on_cloud(self, msg):
        fields = {f.name: f.offset for f in msg.fields}
        xsum = 0.0
        for i in range(msg.width * msg.height):
            xsum += struct.unpack_from('<f', msg.data, i * msg.point_step + fields['x'])[0]
        stamp_us = msg.header.stamp.secs * 1000000 + msg.header.stamp.nsecs // 1000
        with self.lock:
            self.copies[stamp_us] = (msg.width * msg.height, xsum, sorted(fields))

    def test_same_object_in_manager_and_copy_outside(self):
        deadline = rospy.Time.now() + rospy.Duration(60.0)
        while rospy.Time.now() < deadline and not rospy.is_shutdown():
            with self.lock:
                if len(self.reports) >= 15 and len(set(self.reports) & set(self.copies)) >= 15:
                    break
            rospy.sleep(0.1)
        with self.lock:
            reports, copies = dict(self.reports), dict(self.copies)
        self.assertGreaterEqual(len(reports), 15, 'probe reported %d sweeps' % len(reports))
        for stamp, (same, n, xsum) in reports.items():
            self.assertEqual(same, 1, 'sweep %d reached the probe as a different object' % stamp)
            self.assertGreater(n, 1000)
        common = set(reports) & set(copies)
        self.assertGreaterEqual(len(common), 15)
        for stamp in common:
            n, xsum, fields = copies[stamp]
            self.assertEqual(n, reports[stamp][1])
            self.assertAlmostEqual(xsum, reports[stamp][2], delta=1e-3 * max(1.0, abs(xsum)) + 0.01)
            self.assertEqual(fields, ['intensity', 'label', 'ring', 'x', 'y', 'z'])


if __name__ == '__main__':
    rospy.init_node('test_zero_copy')
    rostest.rosrun('lidar_tracking', 'test_zero_copy', ZeroCopy, sys.argv)
