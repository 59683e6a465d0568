#!/usr/bin/env python3
"""rostest: the stages take dynamic_reconfigure; values come back as applied, launch values are
the starting point, and an invalid combination is refused with the current values reported."""
import sys
import unittest

import dynamic_reconfigure.client
import rospy
import rostest


class Reconfigure(unittest.TestCase):
    def client(self, node):
        return dynamic_reconfigure.client.Client('/lidar_tracking/' + node, timeout=20)

    def test_starts_from_launch_values(self):
        self.assertEqual(self.client('ground_removal').get_configuration()['method'], 'zone_pca')
        self.assertEqual(self.client('tracker').get_configuration()['motion_model'], 'imm')

    def test_updates_apply(self):
        self.assertAlmostEqual(self.client('ground_removal').update_configuration({'plane_distance': 0.2})
                               ['plane_distance'], 0.2)
        self.assertEqual(self.client('tracker').update_configuration({'confirm_hits': 3})['confirm_hits'], 3)
        self.assertAlmostEqual(self.client('clustering').update_configuration({'tolerance': 0.7})['tolerance'], 0.7)

    def test_invalid_combination_is_refused(self):
        c = self.client('clustering')
        before = c.get_configuration()
        after = c.update_configuration({'min_points': 50, 'max_points': 10})
        self.assertEqual(after['min_points'], before['min_points'])
        self.assertEqual(after['max_points'], before['max_points'])


if __name__ == '__main__':
    rospy.init_node('test_reconfigure')
    rostest.rosrun('lidar_tracking', 'test_reconfigure', Reconfigure, sys.argv)
