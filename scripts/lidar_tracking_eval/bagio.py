"""Writes a Sequence into a bag with the simulator's topics and frames (needs ROS Python)."""
import json
import os

import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, PointCloud2, PointField
from std_msgs.msg import Header, String
from tf2_msgs.msg import TFMessage

from lidar_tracking.msg import TrackedObject, TrackedObjectArray

from .geometry import rot_to_quat, yaw_quat
from .progress import Progress
from .sequence import CLASS_DONT_CARE
from .truth import boxes_in_odom, count_and_label_points, finite_difference_states



def latched(topic, msg):
    """Connection header of a latched publisher, so players re-latch the topic."""
    return {"topic": topic, "type": msg._type, "md5sum": msg._md5sum,
            "message_definition": msg._full_text, "callerid": "/dataset_to_bag", "latching": "1"}


def ros_time(sec):
    """Stamp rounded to whole microseconds (PCL keeps microseconds only)."""
    us = int(round(sec * 1e6))
    return rospy.Time(us // 1000000, (us % 1000000) * 1000)


def _tf(stamp, parent, child, T):
    m = TransformStamped()
    m.header.stamp = stamp
    m.header.frame_id = parent
    m.child_frame_id = child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = (float(v) for v in T[:3, 3])
    q = rot_to_quat(T[:3, :3])
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = q
    return m


def cloud_msg(pts, header):
    m = PointCloud2()
    m.header = header
    m.height = 1
    m.width = len(pts)
    m.fields = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
                PointField("z", 8, PointField.FLOAT32, 1), PointField("intensity", 12, PointField.FLOAT32, 1),
                PointField("ring", 16, PointField.UINT16, 1), PointField("label", 20, PointField.UINT32, 1)]
    m.is_bigendian = False
    m.point_step = pts.dtype.itemsize
    m.row_step = m.point_step * len(pts)
    m.is_dense = True
    m.data = pts.tobytes()
    return m


def _gt_object(o, hits):
    m = TrackedObject()
    m.id = o["id"]
    m.label = o["label"]
    m.label_confidence = 1.0
    m.pose.position.x, m.pose.position.y, m.pose.position.z = o["x"], o["y"], o["z"]
    q = yaw_quat(o["yaw"])
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
    m.dimensions.x, m.dimensions.y, m.dimensions.z = o["l"], o["w"], o["h"]
    m.yaw = o["yaw"]
    m.velocity.x, m.velocity.y = o["vx"], o["vy"]
    if not o["state_valid"]:
        m.velocity_covariance = [-1.0] * 9  # documented: state unknown (track seen once)
    m.has_yaw_rate = o["state_valid"]
    m.yaw_rate = o["yaw_rate"]
    m.hits = hits
    m.state = TrackedObject.STATE_CONFIRMED
    return m


def write_sequence(seq, out_path, progress=True):
    """Writes out_path atomically: into out_path + '.partial', renamed when complete."""
    tmp = out_path + ".partial"
    stamps = [fr.stamp for fr in seq.frames]
    objs = finite_difference_states(boxes_in_odom(seq), stamps)
    t0 = ros_time(stamps[0])
    bar = Progress(len(seq.frames), "converting %s" % seq.name, enabled=None if progress else False)
    try:
        with rosbag.Bag(tmp, "w") as bag:
            static = TFMessage()
            static.transforms.append(_tf(t0, "base_link", "lidar", seq.T_base_lidar))
            if seq.T_base_camera is not None:
                static.transforms.append(_tf(t0, "base_link", "camera_front", seq.T_base_camera))
            bag.write("/tf_static", static, t0, connection_header=latched("/tf_static", static))
            info_msg = String(data=json.dumps(seq.info, sort_keys=True))
            bag.write("/ground_truth/info", info_msg, t0, connection_header=latched("/ground_truth/info", info_msg))
            for k, fr in enumerate(seq.frames):
                st = ros_time(fr.stamp)
                tf = TFMessage()
                tf.transforms.append(_tf(st, "map", "odom", np.eye(4)))
                tf.transforms.append(_tf(st, "odom", "base_link", fr.T_odom_base))
                bag.write("/tf", tf, st)
                od = Odometry()
                od.header.stamp, od.header.frame_id, od.child_frame_id = st, "odom", "base_link"
                p = fr.T_odom_base[:3, 3]
                od.pose.pose.position.x, od.pose.pose.position.y, od.pose.pose.position.z = (float(v) for v in p)
                q = rot_to_quat(fr.T_odom_base[:3, :3])
                o = od.pose.pose.orientation
                o.x, o.y, o.z, o.w = q
                bag.write("/odom", od, st)

                pts = fr.load_points()
                hits = count_and_label_points(pts, fr.boxes)
                bag.write("/points", cloud_msg(pts, Header(seq=k, stamp=st, frame_id="lidar")), st)
                gt = TrackedObjectArray(header=Header(seq=k, stamp=st, frame_id="odom"))
                gt.objects = [_gt_object(o, h) for o, h in zip(objs[k], hits)]
                bag.write("/ground_truth/objects", gt, st)
                if seq.info.get("dont_care_topic"):
                    dc = TrackedObjectArray(header=Header(seq=k, stamp=st, frame_id="camera_front"))
                    for x1, y1, x2, y2 in fr.dont_care:
                        m = TrackedObject(label=CLASS_DONT_CARE)
                        # Image box in pixels: position = top-left corner, dimensions = size.
                        m.pose.position.x, m.pose.position.y = x1, y1
                        m.dimensions.x, m.dimensions.y = x2 - x1, y2 - y1
                        m.pose.orientation.w = 1.0
                        dc.objects.append(m)
                    bag.write("/ground_truth/dont_care", dc, st)
                if seq.camera is not None:
                    c = seq.camera
                    info = CameraInfo(header=Header(seq=k, stamp=st, frame_id="camera_front"), width=c.width,
                                      height=c.height, distortion_model="plumb_bob", D=c.D, K=c.K, R=c.R, P=c.P)
                    bag.write("/camera_front/camera_info", info, st)
                bar.update()
        bar.close()
        os.replace(tmp, out_path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
