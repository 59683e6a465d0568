"""Reads the input bag (ground truth, tf, camera, DontCare) and the player's output bag into
per-sweep object lists in the fixed frame, with the region flags metrics.py expects."""
import bisect
import json
import math

import numpy as np
import rosbag

from .geometry import inv_tf, make_tf, quat_to_rot, slerp, yaw_of, wrap_angle

DONT_CARE = 255
LABEL_OBJECT_BASE = 1000  # point label of a road user's points: 1000 + its ground-truth id


def _T(tr):
    t, r = tr.translation, tr.rotation
    return make_tf(quat_to_rot(r.x, r.y, r.z, r.w), [t.x, t.y, t.z])


class TfChain:
    """odom -> base_link over time (interpolated), static base_link -> lidar / camera_front."""

    def __init__(self):
        self.t, self.pos, self.quat = [], [], []
        self.static = {}

    def add(self, msg, static):
        for tr in msg.transforms:
            if static:
                self.static[tr.child_frame_id] = _T(tr.transform)
            elif tr.header.frame_id == "odom" and tr.child_frame_id == "base_link":
                r = tr.transform.rotation
                self.t.append(tr.header.stamp.to_sec())
                self.pos.append(np.array([tr.transform.translation.x, tr.transform.translation.y,
                                          tr.transform.translation.z]))
                self.quat.append(np.array([r.x, r.y, r.z, r.w]))

    def odom_base(self, t):
        if not self.t:
            return np.eye(4)
        i = bisect.bisect_left(self.t, t)
        if i < len(self.t) and abs(self.t[i] - t) < 1e-6 or i == 0:
            j = min(i, len(self.t) - 1)
            q, p = self.quat[j], self.pos[j]
        elif i >= len(self.t):
            q, p = self.quat[-1], self.pos[-1]
        else:
            f = (t - self.t[i - 1]) / (self.t[i] - self.t[i - 1])
            q = slerp(self.quat[i - 1], self.quat[i], f)
            p = (1 - f) * self.pos[i - 1] + f * self.pos[i]
        return make_tf(quat_to_rot(*q), p)


def _obj(m, kind):
    o = {"id": int(m.id), "label": int(m.label), "x": m.pose.position.x, "y": m.pose.position.y,
         "z": m.pose.position.z, "l": m.dimensions.x, "w": m.dimensions.y, "h": m.dimensions.z}
    if kind == "det":
        q = m.pose.orientation
        o["yaw"] = yaw_of(quat_to_rot(q.x, q.y, q.z, q.w))
        o["score"] = m.label_confidence
        return o
    o.update(yaw=m.yaw, vx=m.velocity.x, vy=m.velocity.y, has_yaw_rate=bool(m.has_yaw_rate),
             yaw_rate=m.yaw_rate, state=int(m.state), score=m.label_confidence, hits=int(m.hits))
    if kind == "gt":
        o["state_valid"] = not (m.velocity_covariance[0] < 0)
    return o


class Run:
    """All per-sweep data of one evaluated run, aligned on the input bag's /points stamps."""

    def __init__(self, input_bag, output_bag, range_max=50.0, min_points=1, fov=None):
        self.tf = TfChain()
        self.info = {}
        self.camera = None
        gt, dont_care, static = {}, {}, {}
        stamps = []
        with rosbag.Bag(input_bag) as b:
            for topic, m, t in b.read_messages(topics=["/tf", "/tf_static", "/ground_truth/info", "/camera_front/camera_info",
                                                        "/ground_truth/objects", "/ground_truth/dont_care",
                                                        "/ground_truth/static_objects"]):
                if topic in ("/tf", "/tf_static"):
                    self.tf.add(m, topic == "/tf_static")
                elif topic == "/ground_truth/info":
                    self.info = json.loads(m.data)
                elif topic == "/camera_front/camera_info" and self.camera is None:
                    self.camera = m
                elif topic == "/ground_truth/objects":
                    gt[_key(m.header.stamp)] = m
                elif topic == "/ground_truth/dont_care":
                    dont_care[_key(m.header.stamp)] = m
                elif topic == "/ground_truth/static_objects":
                    static[_key(m.header.stamp)] = m
            for _, raw, _ in b.read_messages(topics=["/points"], raw=True):
                import struct
                _, s, ns = struct.unpack_from("<III", raw[1], 0)
                stamps.append((s, ns))
        keys = [_us(s, ns) for s, ns in stamps]
        trk, det, counts = {}, {}, {}
        self.report = {}
        with rosbag.Bag(output_bag) as b:
            for topic, m, t in b.read_messages():
                if topic.endswith("/tracks"):
                    trk[_key(m.header.stamp)] = m
                elif topic.endswith("/detections"):
                    det[_key(m.header.stamp)] = m
                elif topic == "/eval/label_counts":
                    counts[_us(t.secs, t.nsecs)] = json.loads(m.data)
                elif topic == "/eval/player_report":
                    self.report = json.loads(m.data)
        self.dataset = self.info.get("dataset", "simulator")
        self.state_truth = self.info.get("state_truth", "exact")
        use_fov = (self.dataset == "kitti") if fov is None else fov
        self.fov = use_fov and self.camera is not None and "camera_front" in self.tf.static
        self.range_max, self.min_points = range_max, min_points
        self.stamps = [s + ns * 1e-9 for s, ns in stamps]
        self.frames_gt, self.frames_trk, self.frames_det, self.label_counts = [], [], [], []
        self.frames_static = []  # per sweep: static objects with ground truth (simulated hedges), or []
        self.object_bottoms = []  # per entry of label_counts: {object label: box bottom z, lidar frame}
        self.ego = []
        T_bl = self.tf.static.get("lidar", np.eye(4))
        for key, t in zip(keys, self.stamps):
            T_ob = self.tf.odom_base(t)
            self.ego.append(T_ob)
            T_ol = T_ob @ T_bl
            boxes = [(b.pose.position.x, b.pose.position.y, b.dimensions.x, b.dimensions.y)
                     for b in (dont_care[key].objects if key in dont_care else [])]
            g = [_obj(m, "gt") for m in gt[key].objects] if key in gt else []
            for o in g:
                self._flag(o, T_ob, T_ol, boxes)
                o["care"] = o["in_region"] and o["hits"] >= min_points and o["label"] != DONT_CARE
            self.frames_gt.append(g)
            st = [_obj(m, "gt") for m in static[key].objects] if key in static else []
            for o in st:
                self._flag(o, T_ob, T_ol, boxes)
            self.frames_static.append(st)
            if key in trk:
                tr = [_obj(m, "trk") for m in trk[key].objects]
                for o in tr:
                    self._flag(o, T_ob, T_ol, boxes)
                self.frames_trk.append(tr)
            else:
                self.frames_trk.append(None)
            if key in det:
                d = [_obj(m, "det") for m in det[key].objects]
                yaw0 = yaw_of(T_ol[:3, :3])
                for o in d:  # sensor frame -> odom
                    p = T_ol @ np.array([o["x"], o["y"], o["z"], 1.0])
                    o["x"], o["y"], o["z"] = float(p[0]), float(p[1]), float(p[2])
                    o["yaw"] = wrap_angle(o["yaw"] + yaw0)
                    self._flag(o, T_ob, T_ol, boxes)
                self.frames_det.append(d)
            else:
                self.frames_det.append(None)
            if key in counts:
                self.label_counts.append(counts[key])
                # Box bottoms in the lidar frame of this sweep, for "object points kept".
                T_lo = inv_tf(T_ol)
                self.object_bottoms.append({
                    LABEL_OBJECT_BASE + o["id"]: float((T_lo @ np.array([o["x"], o["y"], o["z"], 1.0]))[2]) - o["h"] / 2.0
                    for o in g})
        self.has_point_labels = any((c.get("points_ground") or (0,))[0] or (c.get("points_nonground") or (0,))[0]
                                    for c in self.label_counts)

    def project(self, T_ob, p_odom):
        """Pixel (u, v) and depth of an odom point in camera_front, or None behind the camera."""
        T_oc = T_ob @ self.tf.static["camera_front"]
        pc = inv_tf(T_oc) @ np.array([p_odom[0], p_odom[1], p_odom[2], 1.0])
        if pc[2] <= 0.1:
            return None
        P = np.array(self.camera.P).reshape(3, 4)
        uvw = P @ pc
        return uvw[0] / uvw[2], uvw[1] / uvw[2], pc[2]

    def _flag(self, o, T_ob, T_ol, dont_care_boxes):
        lid = T_ol[:3, 3]
        o["range"] = math.hypot(o["x"] - lid[0], o["y"] - lid[1])
        ok = o["range"] <= self.range_max
        o["dont_care"] = False
        if self.fov and ok:
            uv = self.project(T_ob, (o["x"], o["y"], o["z"]))
            ok = uv is not None and 0 <= uv[0] < self.camera.width
            if ok:
                o["dont_care"] = any(x <= uv[0] <= x + w and y <= uv[1] <= y + h for x, y, w, h in dont_care_boxes)
        o["in_region"] = ok


def _key(stamp):
    return _us(stamp.secs, stamp.nsecs)


def _us(secs, nsecs):
    """Microsecond key (the pipeline's clouds carry PCL's microsecond stamps)."""
    return (secs * 1000000000 + nsecs) // 1000
