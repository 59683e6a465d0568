#!/usr/bin/env python3
"""Play a bag into the running pipeline deterministically and without drops.

For each /points message: publish /clock and every /tf message up to a little past the sweep
stamp (so tf2 can interpolate), the other topics in bag order, then the sweep, and wait until
the pipeline's tracks message with that stamp arrives (timeout: counted missing, reported).
Records the pipeline's tracks and detections and the per-point label counts of the ground /
non-ground clouds into an output bag for evaluate.py, with a JSON report on /eval/player_report.

  lockstep_player.py input.bag --out pipeline_output.bag [--ns /lidar_tracking]
"""
import argparse
import json
import os
import struct
import sys
import threading
import time

import numpy as np
import rosbag
import rospy
from genpy import Message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String

from lidar_tracking.msg import DetectedObjectArray, TrackedObjectArray

CLOUD_TOPICS = ("points_ground", "points_nonground")
NEVER_REPUBLISH = ("/clock",)


def raw_class(pytype):
    """A message class whose instances serialise pre-serialised bytes (no decode/encode)."""
    class Raw(Message):
        __slots__ = ["_buff"]
        _type, _md5sum, _full_text, _has_header = pytype._type, pytype._md5sum, pytype._full_text, False

        def __init__(self, buff=b""):
            self._buff = buff

        def serialize(self, buff):
            buff.write(self._buff)
    return Raw


def header_stamp(raw):
    """Stamp (secs, nsecs) of a message that starts with std_msgs/Header."""
    _, secs, nsecs = struct.unpack_from("<III", raw, 0)
    return secs, nsecs


def stamp_key(secs, nsecs):
    """Stamp in whole microseconds: PCL clouds carry microsecond stamps, so the pipeline's
    outputs can be up to 999 ns earlier than the sweep that produced them."""
    return (secs * 1000000000 + nsecs) // 1000


OBJECT_LABEL_BASE = 1000  # labels >= this: points of road user (label - 1000)


def label_counts(msg):
    """(ground-labelled, other-labelled, unlabelled, object heights) points of a cloud with a
    uint32 'label'. Object heights: {object label: [[z in whole cm (floor), points], ...]} of the
    road-user points (cloud frame), so the evaluator can count points above each box bottom."""
    f = {fl.name: fl for fl in msg.fields}
    if "label" not in f or msg.width * msg.height == 0:
        return None if "label" not in f else (0, 0, 0, {})
    n = msg.width * msg.height
    buf = np.frombuffer(msg.data, dtype=np.uint8).reshape(n, msg.point_step)
    lab = buf[:, f["label"].offset:f["label"].offset + 4].copy().view("<u4").reshape(-1)
    g = int((lab == 1).sum())
    u = int((lab == 0).sum())
    heights = {}
    obj = lab >= OBJECT_LABEL_BASE
    if obj.any() and "z" in f and f["z"].datatype == 7:  # FLOAT32
        z = buf[obj, f["z"].offset:f["z"].offset + 4].copy().view("<f4").reshape(-1)
        zcm = np.floor(z.astype(np.float64) * 100.0).astype(np.int64)
        pairs, cnt = np.unique(np.stack([lab[obj].astype(np.int64), zcm], axis=1), axis=0, return_counts=True)
        for (l, zc), c in zip(pairs.tolist(), cnt.tolist()):
            heights.setdefault(str(l), []).append([zc, c])
    return (g, n - g - u, u, heights)


class Player:
    def __init__(self, a):
        self.a = a
        self.ns = a.ns.rstrip("/")
        self.cv = threading.Condition()
        self.tracks, self.dets, self.clouds = {}, {}, {}
        self.pubs = {}

    def _cb(self, store, key_of):
        def cb(msg):
            with self.cv:
                store[key_of(msg)] = msg
                self.cv.notify_all()
        return cb

    def topic_has_publisher(self, topic):
        try:
            return any(t == topic for t, _ in rospy.get_published_topics())
        except Exception:
            return False

    def run(self):
        a = self.a
        rospy.init_node("lockstep_player", anonymous=False, disable_signals=True)
        key = lambda m: stamp_key(m.header.stamp.secs, m.header.stamp.nsecs)  # noqa: E731
        rospy.Subscriber(self.ns + "/tracks", TrackedObjectArray, self._cb(self.tracks, key), queue_size=100)
        rospy.Subscriber(self.ns + "/detections", DetectedObjectArray, self._cb(self.dets, key), queue_size=100)
        for c in CLOUD_TOPICS:
            store = self.clouds.setdefault(c, {})
            rospy.Subscriber(self.ns + "/" + c, PointCloud2,
                             (lambda s: lambda m: self._cloud_cb(s, m))(store), queue_size=100, buff_size=1 << 26)
        clock = rospy.Publisher("/clock", Clock, queue_size=10)

        bag = rosbag.Bag(a.bag)
        info = bag.get_type_and_topic_info().topics
        types = {t: v.msg_type for t, v in info.items()}
        # tf first into memory (small), everything else streamed in bag order.
        tf_msgs = [(t.to_sec(), raw) for _, raw, t in bag.read_messages(topics=["/tf"], raw=True)]
        gt = [(t, m) for _, m, t in bag.read_messages(topics=["/ground_truth/objects"])]
        pts_type = None
        for _, raw, _ in bag.read_messages(topics=["/points"], raw=True):
            pts_type = raw[4]
            break
        if pts_type is None:
            raise SystemExit("lockstep_player: %s has no /points" % a.bag)
        points_cls = raw_class(pts_type)
        points_pub = rospy.Publisher(a.input_topic, points_cls, queue_size=10)
        tf_pub = None
        if tf_msgs:
            self.tf_class = raw_class(tf_msgs[0][1][4])
            tf_pub = rospy.Publisher("/tf", self.tf_class, queue_size=1000)
        # Publishers of the other topics, made now so that subscribers connect before playing.
        for topic in info:
            if topic in ("/tf", "/points") + NEVER_REPUBLISH or topic.startswith("/ground_truth"):
                continue
            for _, raw, _ in bag.read_messages(topics=[topic], raw=True):
                latch = topic in ("/tf_static", "/map/drivable_area")
                cls = raw_class(raw[4])
                self.pubs[topic] = (rospy.Publisher(topic, cls, queue_size=100, latch=latch), cls)
                break

        # Wait for the pipeline: its input subscriber and our output subscriptions connected.
        deadline = time.monotonic() + a.startup_timeout
        while time.monotonic() < deadline and points_pub.get_num_connections() == 0:
            time.sleep(0.1)
        if points_pub.get_num_connections() == 0:
            raise SystemExit("lockstep_player: nobody subscribes to %s after %.0f s" % (a.input_topic, a.startup_timeout))
        sync_tracks = True
        while time.monotonic() < deadline and not self.topic_has_publisher(self.ns + "/tracks"):
            if self.topic_has_publisher(self.ns + "/detections") and time.monotonic() > deadline - a.startup_timeout + 5:
                break
            time.sleep(0.1)
        if not self.topic_has_publisher(self.ns + "/tracks"):
            sync_tracks = False
            rospy.logwarn("lockstep_player: no publisher of %s/tracks; syncing on detections", self.ns)
        # The tracker's tf listener must hear the very first transforms: a /tf message published
        # before it connected is lost, and the next one only comes with the next sweep.
        while tf_pub is not None and time.monotonic() < deadline and tf_pub.get_num_connections() == 0:
            time.sleep(0.1)
        time.sleep(0.5)  # let the subscriber connections settle

        tf_i = 0
        frames_in, missing = 0, []
        t_start = time.monotonic()
        total = info["/points"].message_count
        for topic, raw, t in bag.read_messages(raw=True, topics=[tp for tp in info if tp not in ("/tf",) + NEVER_REPUBLISH]):
            if topic != "/points":
                pub = self.pubs.get(topic)
                if pub:
                    pub[0].publish(pub[1](raw[1]))
                continue
            secs, nsecs = header_stamp(raw[1])
            stamp = secs + nsecs * 1e-9
            skey = stamp_key(secs, nsecs)
            while tf_i < len(tf_msgs) and tf_msgs[tf_i][0] <= stamp + a.tf_lead:
                tf_pub.publish(self.tf_class(tf_msgs[tf_i][1][1]))
                tf_i += 1
            clock.publish(Clock(clock=rospy.Time(secs, nsecs)))
            time.sleep(0.002)
            points_pub.publish(points_cls(raw[1]))
            frames_in += 1
            want = self.tracks if sync_tracks else self.dets
            with self.cv:
                ok = self.cv.wait_for(lambda: skey in want, timeout=a.timeout)
            if not ok and frames_in == 1 and tf_pub is not None:
                # Start-up race: a stage that subscribed to /tf after the first transforms went
                # out never sees them. Send them, and the first sweep, once more.
                rospy.logwarn("lockstep_player: no output for the first sweep; sending it and its tf again")
                for j in range(tf_i):
                    tf_pub.publish(self.tf_class(tf_msgs[j][1][1]))
                time.sleep(0.2)
                points_pub.publish(points_cls(raw[1]))
                with self.cv:
                    ok = self.cv.wait_for(lambda: skey in want, timeout=a.timeout)
            with self.cv:
                if ok:  # the other outputs of this sweep are published before the tracks
                    self.cv.wait_for(lambda: skey in self.dets and all(
                        skey in self.clouds[c] for c in CLOUD_TOPICS), timeout=a.side_timeout)
            if not ok:
                missing.append(stamp)
                rospy.logwarn("lockstep_player: no output for sweep %.3f within %.1f s", stamp, a.timeout)
            if frames_in % 20 == 0 or frames_in == total:
                sys.stderr.write("lockstep_player: %d/%d sweeps, %.1f s\n" % (frames_in, total, time.monotonic() - t_start))
        while tf_i < len(tf_msgs):  # rest of the tf, so the last sweeps can still resolve
            tf_pub.publish(self.tf_class(tf_msgs[tf_i][1][1]))
            tf_i += 1
        time.sleep(a.side_timeout)
        wall = time.monotonic() - t_start
        report = {"frames_in": frames_in, "frames_out": len(self.tracks), "detections_out": len(self.dets),
                  "synced_on": "tracks" if sync_tracks else "detections", "missing_stamps": missing,
                  "wall_s": round(wall, 2), "bag": os.path.abspath(a.bag)}
        self.write(report, gt)
        print(json.dumps(report))
        return 0

    def _cloud_cb(self, store, msg):
        c = label_counts(msg)
        with self.cv:
            store[stamp_key(msg.header.stamp.secs, msg.header.stamp.nsecs)] = c
            self.cv.notify_all()

    def write(self, report, gt):
        tmp = self.a.out + ".partial"
        with rosbag.Bag(tmp, "w") as out:
            for k in sorted(self.tracks):
                out.write(self.ns + "/tracks", self.tracks[k], us_time(k))
            for k in sorted(self.dets):
                out.write(self.ns + "/detections", self.dets[k], us_time(k))
            stamps = sorted(set(self.clouds[CLOUD_TOPICS[0]]) | set(self.clouds[CLOUD_TOPICS[1]]))
            for k in stamps:
                counts = {c: self.clouds[c].get(k) for c in CLOUD_TOPICS}
                out.write("/eval/label_counts", String(data=json.dumps(counts)), us_time(k))
            for t, m in gt:
                out.write("/ground_truth/objects", m, t)
            t0 = us_time(min(self.tracks)) if self.tracks else rospy.Time(1)
            out.write("/eval/player_report", String(data=json.dumps(report)), t0)
        os.replace(tmp, self.a.out)


def us_time(key):
    return rospy.Time(key // 1000000, (key % 1000000) * 1000)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag")
    ap.add_argument("--out", required=True, help="bag of the pipeline's outputs for evaluate.py")
    ap.add_argument("--ns", default="/lidar_tracking", help="namespace of the pipeline's topics")
    ap.add_argument("--input-topic", default="/points")
    ap.add_argument("--timeout", type=float, default=10.0, help="s to wait for one sweep's tracks")
    ap.add_argument("--side-timeout", type=float, default=0.5, help="s to wait for the other outputs")
    ap.add_argument("--tf-lead", type=float, default=0.05, help="publish tf up to this far past a sweep (s)")
    ap.add_argument("--startup-timeout", type=float, default=60.0)
    a = ap.parse_args(rospy.myargv()[1:])
    return Player(a).run()


if __name__ == "__main__":
    sys.exit(main())
