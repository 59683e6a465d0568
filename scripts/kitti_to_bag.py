#!/usr/bin/env python3
"""Convert one KITTI tracking sequence into a bag with the simulator's topics and frames.

  kitti_to_bag.py <kitti_root> --seq 0000 --out kitti_0000.bag

Topics: /points (lidar), /tf (map->odom, odom->base_link), /tf_static (base_link->lidar,
base_link->camera_front), /odom, /ground_truth/objects (odom), /ground_truth/dont_care (image
boxes), /ground_truth/info (JSON), /camera_front/camera_info. Malformed input: exit code 2.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lidar_tracking_eval.errors import InputError  # noqa: E402
from lidar_tracking_eval import kitti  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root", help="KITTI tracking folder (holds velodyne/, label_02/, calib/, poses/ or oxts/)")
    ap.add_argument("--seq", default="0000", help="sequence number, 4 digits (default 0000)")
    ap.add_argument("--out", required=True, help="output bag")
    ap.add_argument("--sensor-height", type=float, default=kitti.DEFAULT_SENSOR_HEIGHT)
    ap.add_argument("--start-stamp", type=float, default=1000.0, help="stamp of frame 0 (s)")
    ap.add_argument("--max-frames", type=int, default=None)
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    try:
        seq = kitti.read_sequence(a.root, a.seq, a.sensor_height, a.start_stamp, max_frames=a.max_frames)
        from lidar_tracking_eval import bagio
        bagio.write_sequence(seq, a.out, progress=not a.no_progress)
    except InputError as e:
        print("kitti_to_bag: error: %s" % e, file=sys.stderr)
        return 2
    print("kitti_to_bag: wrote %s (%d sweeps)" % (a.out, len(seq.frames)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
