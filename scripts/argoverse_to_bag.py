#!/usr/bin/env python3
"""Convert one Argoverse 1 tracking log into a bag with the simulator's topics and frames.

  argoverse_to_bag.py <log_dir> --out argoverse.bag

Topics: /points (lidar = roof lidar), /tf, /tf_static (base_link->lidar, base_link->camera_front),
/odom, /ground_truth/objects (odom; ids = CRC32 of the track UUID), /ground_truth/info,
/camera_front/camera_info (ring_front_center). Malformed input: exit code 2.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lidar_tracking_eval.errors import InputError  # noqa: E402
from lidar_tracking_eval import argoverse  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log_dir", help="one log folder (holds lidar/, poses/, per_sweep_annotations_amodal/)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--start-stamp", type=float, default=1000.0, help="stamp of the first sweep (s)")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    try:
        seq = argoverse.read_log(a.log_dir, a.start_stamp)
        from lidar_tracking_eval import bagio
        bagio.write_sequence(seq, a.out, progress=not a.no_progress)
    except InputError as e:
        print("argoverse_to_bag: error: %s" % e, file=sys.stderr)
        return 2
    print("argoverse_to_bag: wrote %s (%d sweeps)" % (a.out, len(seq.frames)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
