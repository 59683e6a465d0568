#!/usr/bin/env python3
"""rostest: the tracker's off-road vehicle check (offroad_vehicles.test).

The drivable area is a road |y| <= 4 m in `map` (40 x 40 m, 0.5 m cells), occupied elsewhere;
map -> odom is a 2 m shift in +y and odom -> lidar the identity. Twelve sweeps 0.1 s apart each
hold a still car at (10, -1) in the lidar frame (map y 1: on the road) and a truck-sized box at
(10, 9) (map y 11: 7 m off the road, beyond the 1 m margin), a car at (16, 2.4) (map y 4.4:
0.4 m beside the road, within the 1 m margin, a quarter of its footprint on the road), and a
bench-sized "car" at (-10, 2.8) (map y 4.8: within the margin too, but its footprint wholly off
the road, under offroad_min_footprint). The tracker with the check reports the two cars and
neither the truck nor the bench; the one without reports all four. The one with
map_confirm_hits 3 reports the car on the road from its third sweep, and the car beside the road
only from its sixth (confirm_hits): its centre is off the drivable area itself
(map_confirm_margin 0); that tracker has map_alone_hits off. The one with the defaults reports
the car on the road from its second sweep: no other track comes within map_alone_margin of its
box (map_alone_hits 2).
"""
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from lidar_tracking.msg import DetectedObject, DetectedObjectArray, TrackedObjectArray
from nav_msgs.msg import OccupancyGrid

CAR, TRUCK = 1, 2


def transform(parent, child, stamp, y):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.y = y
    t.transform.rotation.w = 1.0
    return t


def box(label, x, y, length, width, height):
    o = DetectedObject()
    o.label, o.label_confidence, o.num_points = label, 0.5, 200
    o.pose.position.x, o.pose.position.y, o.pose.position.z = x, y, height / 2 - 1.73
    o.pose.orientation.w = 1.0
    o.dimensions.x, o.dimensions.y, o.dimensions.z = length, width, height
    return o


def road_map():
    m = OccupancyGrid()
    m.header.frame_id = "map"
    m.info.resolution, m.info.width, m.info.height = 0.5, 80, 80
    m.info.origin.position.x, m.info.origin.position.y = -20.0, -20.0
    m.info.origin.orientation.w = 1.0
    m.data = [0 if abs(-20.0 + (row + 0.5) * 0.5) <= 4.0 else 100 for row in range(80) for _ in range(80)]
    return m


class OffroadVehicles(unittest.TestCase):
    def test_offroad_truck_is_not_tracked(self):
        got = {"/or/tracks": [], "/or/tracks_no_check": [], "/or/tracks_map_confirm": []}
        cv = threading.Condition()

        def on(topic):
            def cb(msg):
                with cv:
                    got[topic].append(msg)
                    cv.notify_all()
            return cb
        for topic in got:
            rospy.Subscriber(topic, TrackedObjectArray, on(topic))
        map_pub = rospy.Publisher("/or_map", OccupancyGrid, queue_size=1, latch=True)
        det_pub = rospy.Publisher("/or_detections", DetectedObjectArray, queue_size=20)
        tf = tf2_ros.TransformBroadcaster()
        deadline = time.time() + 20
        while time.time() < deadline and (det_pub.get_num_connections() < 3 or map_pub.get_num_connections() < 3):
            time.sleep(0.1)
        map_pub.publish(road_map())
        time.sleep(1.0)  # the map reaches both trackers first
        t0 = rospy.Time.now()
        n = 12
        for k in range(n):
            stamp = t0 + rospy.Duration(0.1 * k)
            tf.sendTransform([transform("map", "odom", stamp, 2.0), transform("odom", "lidar", stamp, 0.0)])
            msg = DetectedObjectArray()
            msg.header.stamp, msg.header.frame_id = stamp, "lidar"
            msg.objects = [box(CAR, 10.0, -1.0, 4.5, 1.8, 1.5), box(TRUCK, 10.0, 9.0, 9.0, 2.8, 2.7),
                           box(CAR, 16.0, 2.4, 4.5, 1.8, 1.5), box(CAR, -10.0, 2.8, 2.7, 1.4, 0.9)]
            det_pub.publish(msg)
            time.sleep(0.15)
        with cv:
            cv.wait_for(lambda: all(len(v) >= n for v in got.values()), timeout=20)
        for topic, msgs in got.items():
            self.assertGreaterEqual(len(msgs), n, topic)
        last = {topic: msgs[-1].objects for topic, msgs in got.items()}
        near = lambda objs, y, x=None: [o for o in objs if abs(o.pose.position.y - y) < 1.0 and
                                        (x is None or abs(o.pose.position.x - x) < 2.0)]
        # odom = lidar here: the car at y -1, the truck at y 9
        self.assertEqual(len(near(last["/or/tracks"], -1.0)), 1, last["/or/tracks"])
        self.assertEqual(near(last["/or/tracks"], -1.0)[0].label, CAR)
        self.assertEqual(near(last["/or/tracks"], 9.0), [], "the off-road truck was tracked")
        self.assertEqual(len(near(last["/or/tracks_no_check"], -1.0)), 1)
        self.assertEqual(len(near(last["/or/tracks_no_check"], 9.0)), 1, "without the check the truck is tracked")
        self.assertEqual(len(near(last["/or/tracks"], 2.4, 16.0)), 1, "a car beside the road is not off-road")
        self.assertEqual(near(last["/or/tracks"], 2.8, -10.0), [], "the bench beside the road was tracked")
        self.assertEqual(len(near(last["/or/tracks_no_check"], 2.8, -10.0)), 1, "without the check the bench is tracked")
        # map_confirm_hits: the messages in stamp order, the k-th after k + 1 sweeps
        fast = sorted(got["/or/tracks_map_confirm"], key=lambda m: m.header.stamp)
        self.assertEqual(len(near(fast[1].objects, -1.0)), 0, "confirmed before its third hit")
        self.assertEqual(len(near(fast[2].objects, -1.0)), 1, "the car on the road is confirmed at its third hit")
        self.assertEqual(len(near(fast[4].objects, 2.4, 16.0)), 0, "the car beside the road was confirmed early")
        self.assertEqual(len(near(fast[-1].objects, 2.4, 16.0)), 1, "the car beside the road is confirmed at confirm_hits")
        # map_alone_hits (the defaults): the car on the road, alone there, at its second hit
        alone = sorted(got["/or/tracks"], key=lambda m: m.header.stamp)
        self.assertEqual(len(near(alone[0].objects, -1.0)), 0, "confirmed at its first hit")
        self.assertEqual(len(near(alone[1].objects, -1.0)), 1, "the car alone on the road is confirmed at its second hit")


if __name__ == "__main__":
    rospy.init_node("test_offroad_vehicles")
    rostest.rosrun("lidar_tracking", "test_offroad_vehicles", OffroadVehicles)
