#!/usr/bin/env python3
"""rostest: the full manager graph gives one tracks message per input sweep.

Counts the TrackedObjectArray messages on ~tracks_topic while synthetic_sweeps.py publishes, and
compares with what it says it sent. With ~expect_tracks, the two moving cars must come out as
confirmed tracks with speeds near the truth (6 and 4 m/s) by the end.
"""
import re
import sys
import threading
import unittest

import rospy
import rostest
from lidar_tracking.msg import TrackedObjectArray
from std_msgs.msg import String


class PipelineOutput(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.tracks = []
        self.done = None
        rospy.Subscriber(rospy.get_param('~tracks_topic', '/lidar_tracking/tracks'), TrackedObjectArray,
                         self.on_tracks, queue_size=1000)
        rospy.Subscriber('/synthetic/done', String, self.on_done)

    def on_tracks(self, msg):
        with self.lock:
            self.tracks.append(msg)

    def on_done(self, msg):
        self.done = msg.data

    def test_one_tracks_message_per_sweep(self):
        deadline = rospy.Time.now() + rospy.Duration(rospy.get_param('~timeout', 60.0))
        while self.done is None and rospy.Time.now() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.1)
        self.assertIsNotNone(self.done, 'the synthetic publisher never finished')
        rospy.sleep(2.0)  # let the last sweeps drain
        counts = dict((k, int(v)) for k, v in re.findall(r'(\w+)=(\d+)', self.done))
        with self.lock:
            n = len(self.tracks)
            last = self.tracks[-1] if self.tracks else None
        expected = counts['good'] + counts.get('cleaned', 0)
        self.assertEqual(n, expected, 'got %d tracks messages for %s' % (n, self.done))
        self.assertEqual(last.header.frame_id, rospy.get_param('~fixed_frame', 'odom'))
        if rospy.get_param('~expect_tracks', True):
            confirmed = [o for o in last.objects if o.state == o.STATE_CONFIRMED]
            speeds = sorted((o.velocity.x ** 2 + o.velocity.y ** 2) ** 0.5 for o in confirmed)
            moving = [s for s in speeds if s > 1.0]
            self.assertGreaterEqual(len(moving), 2, 'confirmed speeds at the end: %s' % speeds)
            self.assertAlmostEqual(moving[-1], 6.0, delta=0.8)
            self.assertAlmostEqual(moving[-2], 4.0, delta=0.8)


if __name__ == '__main__':
    rospy.init_node('test_pipeline_output')
    rostest.rosrun('lidar_tracking', 'test_pipeline_output', PipelineOutput, sys.argv)
