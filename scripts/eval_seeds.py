#!/usr/bin/env python3
"""The tracker's issue-7 targets on several seeds of every simulator preset, in one table
(`make eval-seeds`).

The regression and the README's first tables use each preset's seed-1 bag, which every rule of
the tracker has been measured on; a fresh draw of the same preset (another seed: other parked
cars, other traffic, the same street) shows how far that carries. For every preset and seed a
bag is generated once (make_scenario, no camera; kept as OUT/<preset>-<seed>-<duration>s.bag),
evaluate.py runs the whole pipeline on it with the defaults (or --launch-arg), and the vehicle
figures are collected. Prints a Markdown table, then the worst bag for every target, and as the
very last line one JSON object. Run with the evaluation venv's python, workspace sourced.

  eval_seeds.py [--out DIR] [--presets a,b] [--seeds 1,2,3] [--duration 20] [--launch-arg name:=value]
"""
import argparse
import json
import os
import subprocess
import sys

from lidar_tracking_eval.runner import make_scenario_exe

HERE = os.path.dirname(os.path.abspath(__file__))
PRESETS = ("urban_intersection", "multi_lane", "hilly_street", "crowded_pedestrian")

# Issue 7's targets on the simulator presets: (key, label, the worst value is the min or the max, limit).
TARGETS = (
    ("mota", "vehicle MOTA >= 0.90", min, 0.90),
    ("ids_per_10", "IDS <= 1 per 10 GT tracks", max, 1.0),
    ("speed_rmse", "vehicle speed RMSE <= 0.3 m/s", max, 0.3),
    ("heading_median", "moving-vehicle heading median <= 5 deg", max, 5.0),
    ("yaw_rate_rmse", "vehicle yaw-rate RMSE <= 0.1 rad/s", max, 0.1),
    ("parked_p95", "parked-car speed p95 < 0.2 m/s", max, 0.2),
)


def row_of(result, details):
    """One bag's vehicle figures from evaluate.py's result (last line) and details.json."""
    v = result["tracking"]["vehicle"]
    d = details["tracking"]["vehicle"] or {}
    st = result["state"]
    gt_tracks = d.get("GT_IDS")
    return {
        "mota": v["MOTA"], "hota": v["HOTA"], "ids": v["IDS"], "gt_tracks": gt_tracks,
        "fp": d.get("FP"), "fn": d.get("FN"), "gt": d.get("GT"),
        "ids_per_10": (10.0 * v["IDS"] / gt_tracks) if gt_tracks else None,
        "speed_rmse": st.get("vehicle_speed_rmse"), "heading_median": st.get("moving_vehicle_yaw_err_deg_median"),
        "yaw_rate_rmse": st.get("vehicle_yaw_rate_rmse"), "parked_p95": st.get("parked_vehicle_speed_p95"),
    }


def worst(rows):
    """For every target: the worst bag's value and name, and whether every bag meets it.
    @p rows: {bag name: row_of(...)}; bags without the figure (no moving vehicle, none parked)
    do not count."""
    out = {}
    for key, label, pick, limit in TARGETS:
        have = [(r[key], name) for name, r in rows.items() if r.get(key) is not None]
        if not have:
            out[key] = {"target": label, "worst": None, "bag": None, "met": None}
            continue
        value, name = pick(have)
        if key == "parked_p95":
            met = all(x < limit for x, _ in have)
        elif pick is min:
            met = all(x >= limit for x, _ in have)
        else:
            met = all(x <= limit for x, _ in have)
        out[key] = {"target": label, "worst": value, "bag": name, "met": met}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "output", "eval_seeds"))
    ap.add_argument("--presets", default=",".join(PRESETS))
    ap.add_argument("--seeds", default="1,2,3", help="comma-separated make_scenario seeds")
    ap.add_argument("--duration", type=float, default=20.0, help="seconds per bag")
    ap.add_argument("--launch-arg", action="append", default=[], help="name:=value for lidar_tracking.launch")
    a = ap.parse_args(argv)
    try:
        seeds = [int(s) for s in a.seeds.split(",") if s.strip()]
    except ValueError:
        ap.error("--seeds: comma-separated integers, e.g. 1,2,3")
    presets = [p for p in a.presets.split(",") if p]
    if not seeds or not presets:
        ap.error("no presets or no seeds")
    if not a.duration > 0:
        ap.error("--duration must be > 0")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    rows = {}
    for preset in presets:
        for seed in seeds:
            name = "%s-%d" % (preset, seed)
            bag = os.path.join(out, "%s-%gs.bag" % (name, a.duration))
            if not os.path.exists(bag):
                subprocess.check_call([make_scenario_exe("eval_seeds"), "--preset", preset, "--seed", str(seed),
                                       "--duration", str(a.duration), "--no-camera", "--out", bag])
            run_dir = os.path.join(out, name)
            cmd = [sys.executable, os.path.join(HERE, "evaluate.py"), "--bag", bag, "--out", run_dir]
            for arg in a.launch_arg:
                cmd += ["--launch-arg", arg]
            p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
            if p.returncode != 0:
                sys.exit("eval_seeds: evaluate.py failed (exit %d) on %s" % (p.returncode, name))
            result = json.loads(p.stdout.strip().splitlines()[-1])
            with open(os.path.join(run_dir, "details.json")) as f:
                details = json.load(f)
            rows[name] = row_of(result, details)
            sys.stderr.write("eval_seeds: %s: vehicle MOTA %s\n" % (name, rows[name]["mota"]))

    def f(v, fmt="%.3f"):
        return "–" if v is None else fmt % v
    print("| bag (%g s) | vehicle MOTA / HOTA / IDS (GT tracks) | FP / FN / GT frames | speed RMSE | "
          "moving heading median | yaw-rate RMSE | parked p95 |" % a.duration)
    print("|---|---|---|---|---|---|---|")
    for name, r in rows.items():
        print("| %s | %s / %s / %s (%s) | %s / %s / %s | %s m/s | %s° | %s rad/s | %s m/s |" % (
            name, f(r["mota"]), f(r["hota"]), r["ids"], r["gt_tracks"], r["fp"], r["fn"], r["gt"],
            f(r["speed_rmse"]), f(r["heading_median"], "%.1f"), f(r["yaw_rate_rmse"]), f(r["parked_p95"])))
    w = worst(rows)
    print()
    for key, _, _, _ in TARGETS:
        t = w[key]
        verdict = "–" if t["met"] is None else ("met on every bag" if t["met"] else "MISSED")
        print("%-42s worst %s (%s)  %s" % (t["target"], f(t["worst"]), t["bag"] or "–", verdict))
    sys.stdout.flush()
    print(json.dumps({"duration_s": a.duration, "seeds": seeds, "bags": rows, "targets": w}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
