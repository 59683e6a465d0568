#!/usr/bin/env python3
"""Publishes a short synthetic drive for the rostests: flat ground, two moving cars and a
parked one, with odom -> base_link -> lidar on /tf and /tf_static. Optionally interleaves
malformed clouds (each kind of damage the prefilter must survive) between the good sweeps.

Parameters (private):
  ~num_sweeps (int, 30)      good sweeps to publish
  ~rate (float, 10)          sweeps per second (wall clock)
  ~malformed (bool, false)   publish one malformed cloud after every good sweep
  ~start_delay (float, 2)    seconds to wait for subscribers
On /synthetic/done (std_msgs/String, latched) it finally publishes
"good=<n> bad=<m> cleaned=<c>": c of the m damaged clouds are repairable (all-NaN, zero points).
"""
import math
import struct

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import String

SENSOR_HEIGHT = 1.73
FIELDS = [PointField('x', 0, PointField.FLOAT32, 1), PointField('y', 4, PointField.FLOAT32, 1),
          PointField('z', 8, PointField.FLOAT32, 1), PointField('intensity', 12, PointField.FLOAT32, 1)]


def ground_points(rng):
    r = np.concatenate([np.linspace(3.0, 40.0, 60)])
    a = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    rr, aa = np.meshgrid(r, a)
    pts = np.stack([rr.ravel() * np.cos(aa.ravel()), rr.ravel() * np.sin(aa.ravel()),
                    np.full(rr.size, -SENSOR_HEIGHT) + rng.normal(0, 0.02, rr.size)], axis=1)
    return pts


def box_points(cx, cy, yaw, length, width, height, step=0.1):
    """Points on the four sides and the roof of a box standing on the ground (sensor frame)."""
    xs = np.arange(-length / 2, length / 2 + 1e-6, step)
    ys = np.arange(-width / 2, width / 2 + 1e-6, step)
    zs = np.arange(0.2, height + 1e-6, step)
    sides = []
    for y in (-width / 2, width / 2):
        X, Z = np.meshgrid(xs, zs)
        sides.append(np.stack([X.ravel(), np.full(X.size, y), Z.ravel()], axis=1))
    for x in (-length / 2, length / 2):
        Y, Z = np.meshgrid(ys, zs)
        sides.append(np.stack([np.full(Y.size, x), Y.ravel(), Z.ravel()], axis=1))
    X, Y = np.meshgrid(xs, ys)
    sides.append(np.stack([X.ravel(), Y.ravel(), np.full(X.size, height)], axis=1))
    p = np.concatenate(sides)
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.empty_like(p)
    out[:, 0] = cx + c * p[:, 0] - s * p[:, 1]
    out[:, 1] = cy + s * p[:, 0] + c * p[:, 1]
    out[:, 2] = p[:, 2] - SENSOR_HEIGHT
    return out


def cars_at(t):
    """(x, y, yaw) of the scene's cars at time t, in the sensor frame (ego parked at the origin)."""
    return [(-15.0 + 6.0 * t, 5.0, 0.0), (20.0 - 4.0 * t, -4.0, math.pi), (8.0, 9.0, 0.3)]


def make_cloud(points, stamp, frame='lidar'):
    msg = PointCloud2()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.height = 1
    msg.width = len(points)
    msg.fields = FIELDS
    msg.is_bigendian = False
    msg.point_step = 16
    msg.row_step = 16 * len(points)
    data = np.zeros((len(points), 4), dtype=np.float32)
    data[:, :3] = points
    data[:, 3] = 10.0
    msg.data = data.tobytes()
    msg.is_dense = True
    return msg


# Damage the prefilter repairs (it drops the bad points) rather than rejecting the cloud: these
# still produce one (empty) output downstream.
CLEANED = ('all NaN', 'zero points')


def malformed(kind, stamp):
    """One damaged cloud per kind; returns (description, msg)."""
    pts = np.array([[5.0, 0.0, -1.0], [6.0, 0.0, -1.0], [7.0, 0.0, -1.0]], dtype=np.float32)
    msg = make_cloud(pts, stamp)
    if kind == 0:
        msg.fields = [f for f in FIELDS if f.name != 'z']
        return 'no z field', msg
    if kind == 1:
        msg.point_step = 8
        return 'point_step too small', msg
    if kind == 2:
        msg.data = msg.data[:20]
        return 'truncated data', msg
    if kind == 3:
        nan = np.full((50, 3), np.nan, dtype=np.float32)
        return 'all NaN', make_cloud(nan, stamp)
    if kind == 4:
        return 'zero points', make_cloud(np.zeros((0, 3), dtype=np.float32), stamp)
    msg.fields = [PointField('x', 0, PointField.INT16, 1), PointField('y', 4, PointField.FLOAT32, 1),
                  PointField('z', 8, PointField.FLOAT32, 1)]
    return 'int16 coordinates', msg


def transform(stamp, parent, child, x=0.0, y=0.0, z=0.0):
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    t.transform.rotation.w = 1.0
    return t


def main():
    rospy.init_node('synthetic_sweeps')
    num = rospy.get_param('~num_sweeps', 30)
    rate = rospy.get_param('~rate', 10.0)
    bad = rospy.get_param('~malformed', False)
    rospy.sleep(rospy.get_param('~start_delay', 2.0))
    pub = rospy.Publisher('/points', PointCloud2, queue_size=100)
    done = rospy.Publisher('/synthetic/done', String, queue_size=1, latch=True)
    static = tf2_ros.StaticTransformBroadcaster()
    static.sendTransform(transform(rospy.Time.now(), 'base_link', 'lidar', z=SENSOR_HEIGHT))
    tfb = tf2_ros.TransformBroadcaster()
    rng = np.random.default_rng(7)
    ground = ground_points(rng)
    rospy.sleep(1.0)
    sent_bad = 0
    cleaned = 0
    start = rospy.Time.now()
    period = rospy.Duration(1.0 / rate)
    for k in range(num):
        if rospy.is_shutdown():
            return
        stamp = start + period * k
        t = (stamp - start).to_sec()
        tfb.sendTransform(transform(stamp, 'odom', 'base_link'))
        tfb.sendTransform(transform(stamp + period * 0.5, 'odom', 'base_link'))
        pts = [ground] + [box_points(x, y, yaw, 4.5, 1.8, 1.5) for x, y, yaw in cars_at(t)]
        pub.publish(make_cloud(np.concatenate(pts), stamp))
        rospy.sleep(period * 0.5)
        if bad:
            what, msg = malformed(sent_bad % 6, stamp + period * 0.25)
            pub.publish(msg)
            sent_bad += 1
            cleaned += what in CLEANED
            rospy.loginfo('published malformed cloud: %s', what)
        rospy.sleep(period * 0.5)
    rospy.sleep(1.0)
    done.publish(String(data='good=%d bad=%d cleaned=%d' % (num, sent_bad, cleaned)))
    rospy.spin()


if __name__ == '__main__':
    main()
