#!/usr/bin/env python3
"""Watches a pipeline run: one line per sweep (points in, clusters, confirmed tracks, latency)
and, at shutdown, a summary. Writes tracks.csv and summary.json into ~out_dir.

Latency is wall-clock time from this node receiving a sweep on ~points_topic to receiving the
tracks message with the same stamp: the whole pipeline plus two hops of transport.
"""
import json
import os
import time

import rospy
from lidar_tracking.msg import DetectedObjectArray, TrackedObjectArray
from sensor_msgs.msg import PointCloud2


class Monitor:
    def __init__(self):
        self.out_dir = rospy.get_param('~out_dir', '.')
        os.makedirs(self.out_dir, exist_ok=True)
        ns = rospy.get_param('~ns', '/lidar_tracking')
        self.arrival = {}
        self.points = {}
        self.clusters = {}
        self.rows = []
        self.sweeps_in = 0
        self.latencies = []
        self.pending = {}
        self.track_ids = set()
        self.csv = open(os.path.join(self.out_dir, 'tracks.csv'), 'w')
        self.csv.write('stamp,id,label,state,x,y,z,yaw,length,width,height,vx,vy,yaw_rate,hits,age\n')
        rospy.Subscriber(rospy.get_param('~points_topic', '/points'), PointCloud2, self.on_points, queue_size=100)
        rospy.Subscriber(ns + '/detections', DetectedObjectArray, self.on_detections, queue_size=100)
        rospy.Subscriber(ns + '/tracks', TrackedObjectArray, self.on_tracks, queue_size=100)
        rospy.on_shutdown(self.summary)
        print('%6s %10s %9s %8s %9s %8s' % ('sweep', 'stamp', 'points', 'clusters', 'confirmed', 'ms'), flush=True)

    @staticmethod
    def key(stamp):
        return stamp.secs * 1000000 + stamp.nsecs // 1000

    def on_points(self, msg):
        k = self.key(msg.header.stamp)
        self.arrival[k] = time.monotonic()
        self.points[k] = msg.width * msg.height
        self.sweeps_in += 1

    def on_detections(self, msg):
        k = self.key(msg.header.stamp)
        self.clusters[k] = len(msg.objects)
        if k in self.pending:  # the tracks overtook their detections on the way here
            self.report(k, *self.pending.pop(k))

    def on_tracks(self, msg):
        k = self.key(msg.header.stamp)
        now = time.monotonic()
        ms = (now - self.arrival[k]) * 1000.0 if k in self.arrival else float('nan')
        if ms == ms:
            self.latencies.append(ms)
        if k in self.clusters:
            self.report(k, msg, ms)
        else:
            self.pending[k] = (msg, ms)
        self.write_csv(msg)

    def report(self, k, msg, ms):
        confirmed = [o for o in msg.objects if o.state == o.STATE_CONFIRMED]
        self.track_ids.update(o.id for o in confirmed)
        self.rows.append(len(confirmed))
        print('%6d %10.2f %9d %8d %9d %8.1f' % (len(self.rows), msg.header.stamp.to_sec(), self.points.get(k, -1),
                                                 self.clusters.pop(k), len(confirmed), ms), flush=True)

    def write_csv(self, msg):
        for o in msg.objects:
            self.csv.write('%.6f,%d,%d,%d,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%d,%.2f\n' % (
                msg.header.stamp.to_sec(), o.id, o.label, o.state, o.pose.position.x, o.pose.position.y,
                o.pose.position.z, o.yaw, o.dimensions.x, o.dimensions.y, o.dimensions.z, o.velocity.x,
                o.velocity.y, o.yaw_rate, o.hits, o.age))

    def summary(self):
        for k in sorted(self.pending):
            self.report(k, *self.pending[k])
        self.csv.close()
        lat = sorted(self.latencies)
        s = {
            'sweeps_in': self.sweeps_in,
            'tracks_messages_out': len(self.rows),
            'distinct_confirmed_tracks': len(self.track_ids),
            'mean_confirmed_per_sweep': (sum(self.rows) / len(self.rows)) if self.rows else 0.0,
            'latency_ms_median': lat[len(lat) // 2] if lat else None,
            'latency_ms_p95': lat[min(len(lat) - 1, int(0.95 * len(lat)))] if lat else None,
        }
        with open(os.path.join(self.out_dir, 'summary.json'), 'w') as f:
            json.dump(s, f, indent=2)
        print('summary: %s' % json.dumps(s), flush=True)
        print('outputs: %s/tracks.csv, %s/summary.json' % (self.out_dir, self.out_dir), flush=True)


if __name__ == '__main__':
    rospy.init_node('demo_monitor')
    Monitor()
    rospy.spin()
