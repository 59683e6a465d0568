#!/usr/bin/env python3
"""Ground segmentation per simulator preset and per method, in one table (`make ground-eval`).

For every preset a short bag is generated once (make_scenario, seed 1, no camera; kept in
OUT/<preset>.bag), then evaluate.py runs the whole pipeline on it with each ground method
(`--launch-arg ground_method:=...`, everything else default) and its ground precision /
recall / F1 and object points kept are collected. Prints a Markdown table and, as the very last
line, one JSON object. Run with the evaluation venv's python, workspace sourced.

  ground_eval.py [--out DIR] [--duration 8] [--seed 1] [--presets a,b] [--methods zone_pca,plane_ransac]
"""
import argparse
import json
import os
import subprocess
import sys

from lidar_tracking_eval.runner import make_scenario_exe

HERE = os.path.dirname(os.path.abspath(__file__))
PRESETS = ("urban_intersection", "multi_lane", "hilly_street", "crowded_pedestrian")
METHODS = ("zone_pca", "plane_ransac")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "output", "ground_eval"))
    ap.add_argument("--duration", type=float, default=8.0, help="seconds per preset bag")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--presets", default=",".join(PRESETS))
    ap.add_argument("--methods", default=",".join(METHODS))
    a = ap.parse_args(argv)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    rows = {}
    for preset in a.presets.split(","):
        bag = os.path.join(out, "%s-%d-%gs.bag" % (preset, a.seed, a.duration))
        if not os.path.exists(bag):
            subprocess.check_call([make_scenario_exe("ground_eval"), "--preset", preset, "--seed", str(a.seed),
                                   "--duration", str(a.duration), "--no-camera", "--out", bag])
        for method in a.methods.split(","):
            run_dir = os.path.join(out, "%s_%s" % (preset, method))
            p = subprocess.run([sys.executable, os.path.join(HERE, "evaluate.py"), "--bag", bag, "--out", run_dir,
                                "--launch-arg", "ground_method:=%s" % method], stdout=subprocess.PIPE, text=True)
            if p.returncode != 0:
                sys.exit("ground_eval: evaluate.py failed (exit %d) on %s with %s" % (p.returncode, preset, method))
            g = json.loads(p.stdout.strip().splitlines()[-1])["ground"]
            rows.setdefault(preset, {})[method] = g
            sys.stderr.write("ground_eval: %s %s: F1 %s\n" % (preset, method, g.get("f1")))

    def f(v):
        return "–" if v is None else "%.3f" % v
    methods = a.methods.split(",")
    print("| preset (seed %d, %g s) | %s |" % (a.seed, a.duration, " | ".join(
        "%s P / R / F1 / obj. kept" % m for m in methods)))
    print("|---|%s" % ("---|" * len(methods)))
    for preset, by in rows.items():
        print("| %s | %s |" % (preset, " | ".join("%s / %s / **%s** / %s" % (
            f(by[m]["precision"]), f(by[m]["recall"]), f(by[m]["f1"]), f(by[m].get("object_points_kept")))
            for m in methods)))
    sys.stdout.flush()
    print(json.dumps({"seed": a.seed, "duration_s": a.duration, "ground": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
