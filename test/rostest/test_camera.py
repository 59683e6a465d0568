#!/usr/bin/env python3
"""rostest: CameraOverlayNodelet and ImageMaskFilterNodelet in one manager, on synthetic inputs.

Camera `cam` (64 x 48, fx = fy = 50, cx = 32, cy = 24, no distortion) sits at the lidar's origin
looking along lidar x (optical frame: z forward, x right, y down). A lidar point (x, y, z) lands
on pixel u = 32 - 50 y / x, v = 24 - 50 z / x at depth x.
"""
import struct
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import TransformStamped
from lidar_tracking.msg import TrackedObject, TrackedObjectArray
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

W, H, F, CX, CY = 64, 48, 50.0, 32.0, 24.0
BACKGROUND = 40
FIELDS = [PointField('x', 0, PointField.FLOAT32, 1), PointField('y', 4, PointField.FLOAT32, 1),
          PointField('z', 8, PointField.FLOAT32, 1), PointField('intensity', 12, PointField.FLOAT32, 1),
          PointField('ring', 16, PointField.UINT16, 1), PointField('label', 20, PointField.UINT32, 1)]
# (lidar x, y, z, label): label says whether the mask filter must keep the point (1) or not (0)
POINTS = [
    (10.0, -1.0, -0.4, 1),   # pixel (37, 26), depth 10: inside the mask
    (10.0, 1.0, 0.4, 0),     # pixel (27, 22): observed, off the mask
    (-10.0, 0.0, 0.0, 0),    # behind the camera: nobody sees it
    (10.0, -1.6, -0.4, 1),   # pixel (40, 26): the mask's last column
    (10.0, -2.0, -0.4, 1),   # pixel (42, 26): 2 px off, kept by dilation_px = 2
    (10.0, -2.2, -0.4, 0),   # pixel (43, 26): 3 px off
]
MASK_RECT = (34, 23, 40, 29)  # x0, y0, x1, y1 inclusive, instance id 5


def depth_colour(depth, near=2.0, far=60.0):
    """BGR of CameraOverlayNodelet's depth ramp (red near ... blue far), as camera_projection.cpp."""
    t = min(1.0, max(0.0, (depth - near) / (far - near)))
    h = 4.0 * t
    sector = min(3, int(h))
    f = h - sector
    r, g, b = [(1, f, 0), (1 - f, 1, 0), (0, 1, f), (0, 1 - f, 1)][sector]
    return tuple(int(round(255 * c)) for c in (b, g, r))


def cloud_msg(header):
    data = b''.join(struct.pack('<ffffHxxI', x, y, z, 0.0, 0, label) for x, y, z, label in POINTS)
    return PointCloud2(header=header, height=1, width=len(POINTS), fields=FIELDS, is_bigendian=False,
                       point_step=24, row_step=24 * len(POINTS), data=data, is_dense=True)


class Camera(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.overlays = []
        self.masked = {}
        latched = dict(queue_size=1, latch=True)
        self.tf_pub = rospy.Publisher('/tf_static', TFMessage, **latched)
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = 'lidar', 'cam'
        t.transform.rotation.x, t.transform.rotation.y = -0.5, 0.5
        t.transform.rotation.z, t.transform.rotation.w = -0.5, 0.5
        self.tf_pub.publish(TFMessage([t]))
        self.info_pub = rospy.Publisher('/test/camera_info', CameraInfo, queue_size=10)
        self.image_pub = rospy.Publisher('/test/image', Image, queue_size=10)
        self.mask_pub = rospy.Publisher('/test/mask', Image, queue_size=10)
        self.cloud_pub = rospy.Publisher('/test/points', PointCloud2, queue_size=10)
        self.tracks_pub = rospy.Publisher('/test/tracks', TrackedObjectArray, queue_size=10)
        rospy.Subscriber('/test/points_masked', PointCloud2, self.on_masked, queue_size=100)

    def on_overlay(self, msg):
        with self.lock:
            self.overlays.append(msg)

    def on_masked(self, msg):
        pts = [struct.unpack_from('<fffxxxxxxxxI', msg.data, i * msg.point_step)
               for i in range(msg.width * msg.height)]
        with self.lock:
            self.masked[msg.header.stamp.to_nsec()] = pts

    def image_subscribers(self):
        _, subs, _ = rospy.get_master().getSystemState()[2]
        for topic, nodes in subs:
            if topic == '/test/image':
                return nodes
        return []

    def publish_round(self, stamp, with_mask):
        h = Header(stamp=stamp, frame_id='cam')
        info = CameraInfo(header=h, width=W, height=H, distortion_model='plumb_bob', D=[0.0] * 5,
                          K=[F, 0, CX, 0, F, CY, 0, 0, 1], R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                          P=[F, 0, CX, 0, 0, F, CY, 0, 0, 0, 1, 0])
        self.info_pub.publish(info)
        self.image_pub.publish(Image(header=h, height=H, width=W, encoding='rgb8', step=3 * W,
                                     data=bytes([BACKGROUND]) * (3 * W * H)))
        if with_mask:
            mask = np.zeros((H, W), np.uint16)
            x0, y0, x1, y1 = MASK_RECT
            mask[y0:y1 + 1, x0:x1 + 1] = 5
            self.mask_pub.publish(Image(header=h, height=H, width=W, encoding='16UC1', step=2 * W,
                                        data=mask.tobytes()))
        lh = Header(stamp=stamp, frame_id='lidar')
        self.cloud_pub.publish(cloud_msg(lh))
        track = TrackedObject(id=7, state=TrackedObject.STATE_CONFIRMED)
        track.pose.position.x = 20.0
        track.pose.orientation.w = 1.0
        track.dimensions.x = track.dimensions.y = track.dimensions.z = 2.0
        track.velocity.x = 3.0
        self.tracks_pub.publish(TrackedObjectArray(header=lh, objects=[track]))

    def test_overlay_and_mask_filter(self):
        rospy.sleep(1.0)
        self.assertEqual(self.image_subscribers(), [], 'the overlay must not subscribe the image while unwatched')
        sub = rospy.Subscriber('/cam/overlay', Image, self.on_overlay, queue_size=100)
        deadline = rospy.Time.now() + rospy.Duration(10.0)
        while not self.image_subscribers() and rospy.Time.now() < deadline:
            rospy.sleep(0.1)
        self.assertNotEqual(self.image_subscribers(), [], 'the overlay did not subscribe the image once watched')

        base = rospy.Time(1000)
        masked_stamps, plain_stamps = [], []
        deadline = rospy.Time.now() + rospy.Duration(40.0)
        k = 0
        while rospy.Time.now() < deadline:
            stamp = base + rospy.Duration(0.2 * k)
            # Every other round has no mask: that sweep must pass through unfiltered.
            with_mask = k % 2 == 0
            (masked_stamps if with_mask else plain_stamps).append(stamp.to_nsec())
            self.publish_round(stamp, with_mask)
            k += 1
            rospy.sleep(0.2)
            with self.lock:
                done = (len(self.overlays) >= 3 and len(set(self.masked) & set(masked_stamps)) >= 2
                        and len(set(self.masked) & set(plain_stamps)) >= 2)
            if done:
                break
        rospy.sleep(0.5)
        with self.lock:
            overlays, masked = list(self.overlays), dict(self.masked)

        self.assertGreaterEqual(len(overlays), 3, 'overlay images received')
        img = overlays[-1]
        self.assertEqual((img.encoding, img.width, img.height), ('bgr8', W, H))
        px = np.frombuffer(img.data, np.uint8).reshape(H, W, 3)
        self.assertEqual(tuple(int(c) for c in px[26, 37]), depth_colour(10.0), 'pixel of the point at depth 10')
        self.assertEqual(tuple(int(c) for c in px[22, 27]), depth_colour(10.0))
        self.assertEqual(tuple(int(c) for c in px[5, 5]), (BACKGROUND,) * 3, 'untouched pixel')
        # The track's box (20 m ahead, 2 m cube) spans u, v = 32 +- 2.6 around the centre.
        box_area = px[20:29, 28:37].reshape(-1, 3)
        self.assertTrue(any(tuple(c) != (BACKGROUND,) * 3 for c in box_area), 'no box drawn')

        filtered = [masked[s] for s in masked_stamps if s in masked]
        self.assertGreaterEqual(len(filtered), 2)
        expected = sorted((x, y, z) for x, y, z, keep in POINTS if keep)
        for pts in filtered:
            got = sorted((round(x, 3), round(y, 3), round(z, 3)) for x, y, z, _ in pts)
            self.assertEqual(got, [tuple(round(v, 3) for v in p) for p in expected])
        passed = [masked[s] for s in plain_stamps if s in masked]
        self.assertGreaterEqual(len(passed), 2)
        for pts in passed:
            self.assertEqual(len(pts), len(POINTS), 'a sweep without a mask passes through unfiltered')

        sub.unregister()
        deadline = rospy.Time.now() + rospy.Duration(10.0)
        while self.image_subscribers() and rospy.Time.now() < deadline:
            rospy.sleep(0.1)
        self.assertEqual(self.image_subscribers(), [], 'the overlay kept the image subscribed after the last viewer left')


if __name__ == '__main__':
    rospy.init_node('test_camera')
    rostest.rosrun('lidar_tracking', 'test_camera', Camera, sys.argv)
