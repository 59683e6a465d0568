#!/usr/bin/env python3
"""Evaluate the lidar_tracking pipeline on a bag (simulator or converted dataset).

  evaluate.py --bag X.bag [--out DIR]                     run the pipeline on X.bag and score it
  evaluate.py --kitti DIR [--seq 0000] [--out DIR]         convert KITTI first, then the same
  evaluate.py --bag X.bag --score-only DIR/pipeline_output.bag   re-score a recorded run

Scores CLEAR MOT (py-motmetrics) and HOTA (TrackEval) per class group, detection recall /
precision, state errors and ground segmentation; writes table.txt, result.json, PNG plots and
kitti_tracks.txt under the output folder, and prints the JSON result as the very last line.
Run it with the evaluation venv's python (scripts/setup_venv.sh), workspace sourced.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from lidar_tracking_eval import metrics  # noqa: E402
from lidar_tracking_eval.matching import Matcher  # noqa: E402

TRACK_KEYS = ("MOTA", "MOTP", "HOTA", "IDS", "FRAG")


def score(input_bag, output_bag, a):
    from lidar_tracking_eval.loading import Run
    run = Run(input_bag, output_bag, range_max=a.range, min_points=a.min_points,
              fov=None if a.fov == "auto" else a.fov == "on")
    matcher = Matcher(a.match, a.dist if a.match == "distance" else a.iou)
    have_tracks = any(t is not None for t in run.frames_trk)
    details = {"tracking": {}}
    result = {"frames_in": run.report.get("frames_in"), "frames_out": run.report.get("frames_out"), "tracking": {}}
    for g, labels in list(metrics.GROUPS.items()) + [("all", None)]:
        d = metrics.mot_metrics(run.frames_gt, run.frames_trk, matcher, labels) if have_tracks else None
        details["tracking"][g] = d
        if g != "all":
            result["tracking"][g] = {k: (d[k] if d else None) for k in TRACK_KEYS}
    det, det_samples = metrics.detection_metrics(run.frames_gt, run.frames_det, 1.0)
    details["detection"] = det
    result["detection"] = {k: det[k] for k in ("recall", "precision", "heading_err_deg_median")}
    details["detection_targets"] = metrics.detection_targets(run.frames_gt, run.frames_det, frames_static=run.frames_static)
    result["detection_targets"] = details["detection_targets"]
    st, st_samples = metrics.state_metrics(run.frames_gt, run.frames_trk, matcher)
    details["state"] = st
    result["state"] = {k: st[k] for k in ("speed_rmse", "velocity_rmse", "yaw_err_deg_median", "yaw_rate_rmse",
                                          "vehicle_speed_rmse", "vehicle_yaw_rate_rmse",
                                          "moving_vehicle_yaw_err_deg_median", "parked_vehicle_speed_median",
                                          "parked_vehicle_speed_p95")}
    result["ground"] = metrics.ground_metrics(run.label_counts) if run.has_point_labels else \
        {"precision": None, "recall": None, "f1": None}
    result["ground"].update(metrics.object_points_kept(run.label_counts, run.object_bottoms))
    details["state_truth"] = run.state_truth
    return run, matcher, result, details, det_samples, st_samples


def rounded(x):
    if isinstance(x, float):
        return round(x, 4)
    if isinstance(x, dict):
        return {k: rounded(v) for k, v in x.items()}
    return x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--bag", help="input bag (make_scenario output or a converted dataset)")
    src.add_argument("--kitti", help="KITTI tracking folder; converted to a bag first")
    ap.add_argument("--seq", default="0000")
    ap.add_argument("--out", help="output folder (default output/eval/<bag name>)")
    ap.add_argument("--match", choices=("distance", "iou"), default="distance")
    ap.add_argument("--dist", type=float, default=2.0, help="BEV centre distance threshold (m)")
    ap.add_argument("--iou", type=float, default=0.25, help="BEV IoU threshold")
    ap.add_argument("--range", type=float, default=50.0, help="range limit from the lidar (m)")
    ap.add_argument("--min-points", type=int, default=1, help="GT boxes with fewer lidar points are ignored")
    ap.add_argument("--fov", choices=("auto", "on", "off"), default="auto",
                    help="front-camera FOV only (auto: on for KITTI)")
    ap.add_argument("--timeout", type=float, default=10.0, help="s to wait for one sweep's tracks")
    ap.add_argument("--score-only", metavar="OUTPUT_BAG", help="score a recorded pipeline_output.bag")
    ap.add_argument("--launch-arg", action="append", default=[], help="name:=value for lidar_tracking.launch")
    a = ap.parse_args(argv)
    t_start = time.monotonic()

    name = os.path.splitext(os.path.basename(a.bag))[0] if a.bag else "kitti_%s" % a.seq
    out = os.path.abspath(a.out or os.path.join(HERE, "..", "output", "eval", name))
    os.makedirs(out, exist_ok=True)
    bag = a.bag
    if a.kitti:
        bag = os.path.join(out, "kitti_%s.bag" % a.seq)
        if not os.path.exists(bag):
            rc = subprocess.call(["/usr/bin/python3", os.path.join(HERE, "kitti_to_bag.py"), a.kitti, "--seq", a.seq,
                                  "--out", bag])
            if rc != 0:
                return rc
    if not os.path.exists(bag):
        print("evaluate: error: %s does not exist" % bag, file=sys.stderr)
        return 2
    if a.score_only:
        out_bag = a.score_only
    else:
        from lidar_tracking_eval.runner import PipelineError, run_pipeline
        try:
            out_bag, report = run_pipeline(os.path.abspath(bag), out, a.launch_arg, a.timeout)
        except PipelineError as e:
            print("evaluate: error: %s" % e, file=sys.stderr)
            return 2
        print("evaluate: player: %d sweeps in, %d tracks out, %d detections out, %.1f s"
              % (report["frames_in"], report["frames_out"], report["detections_out"], report["wall_s"]), file=sys.stderr)

    run, matcher, result, details, det_s, st_s = score(bag, out_bag, a)
    from lidar_tracking_eval import report as rep
    text = rep.table(result, details, run, matcher)
    files = rep.plots(run, det_s, st_s, out)
    n = rep.kitti_results(run, os.path.join(out, "kitti_tracks.txt"))
    result = rounded(result)
    with open(os.path.join(out, "table.txt"), "w") as f:
        f.write(text + "\n")
    with open(os.path.join(out, "result.json"), "w") as f:
        json.dump(result, f, indent=1)
    with open(os.path.join(out, "details.json"), "w") as f:
        json.dump(rounded(details), f, indent=1)
    print(text)
    print("outputs in %s: table.txt result.json details.json kitti_tracks.txt (%d rows) %s (%.0f s)"
          % (out, n, " ".join(os.path.basename(p) for p in files), time.monotonic() - t_start))
    sys.stdout.flush()
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
