#!/usr/bin/env python3
"""Metric regression of the whole pipeline on the shared KITTI split and the default scenario.

Thresholds are the values measured on the commit that set them minus a small margin. Raise them
when the pipeline improves; never lower one without saying why in the commit message.
"""
import json
import shutil
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))
SHARED_KITTI = os.path.join(ROOT, "..", "shared", "data", "kitti_tracking_0000")
VENV_PY = os.path.join(ROOT, ".venv", "bin", "python")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from lidar_tracking_eval.runner import built_tool  # noqa: E402  (standard library only)

# Measured with the default options (BEV centre distance 2 m, range 50 m), minus a margin.
# "MIN": value >= threshold, "MAX": value <= threshold (errors).
# History: first measured on main 466a5e7 (zone_pca ground, Euclidean clustering, CV tracker).
# Re-measured after the IMM tracker became the default: HOTA, IDS, speed and heading errors
# improved on both data sets and their thresholds were raised; vehicle MOTA fell (scenario
# 0.219 -> 0.155, KITTI -0.43 -> -0.76) because more static clutter clusters (walls, poles,
# hedges, still published as CLASS_UNKNOWN) survive as confirmed tracks; the clustering issue's
# classification is what removes those false positives.
# Re-measured when the tracker stopped tracking unknown-class detections, the clustering's
# threshold became range-adaptive and a track's class needed its share of the votes: every
# figure improved or held except KITTI speed RMSE (0.409 -> 0.467 m/s, still under its
# threshold), KITTI vehicle HOTA (0.354 -> 0.380) and scenario vehicle HOTA (0.396 -> 0.412).
# Re-measured when fragment joining's gap became range-adaptive (merge_gap_range_factor 0.04):
# vehicle MOTA 0.366 -> 0.387 (scenario) and 0.413 -> 0.464 (KITTI), KITTI vehicle HOTA 0.488 ->
# 0.498, parked-car split 0.27 -> 0.25; scenario vehicle speed RMSE 0.227 -> 0.277 m/s (still
# under its threshold and the 0.3). KITTI vehicle MOTA's threshold raised.
# Re-measured when still tracks started coasting for still_max_misses (10) sweeps: scenario
# vehicle MOTA 0.387 -> 0.418, HOTA 0.438 -> 0.517, IDS 34 -> 21; KITTI vehicle MOTA 0.464 ->
# 0.485, HOTA 0.498 -> 0.504; scenario parked-vehicle speed p95 0.054 -> 0.078 m/s (under its
# threshold). Vehicle MOTA / HOTA thresholds raised, a scenario IDS ceiling added.
# Re-measured when vehicle tracks started taking their own cyclist/pedestrian-sized partial views
# (vehicle_partial_views): scenario vehicle MOTA 0.418 -> 0.450, HOTA 0.517 -> 0.545, parked
# speed p95 0.078 -> 0.069; KITTI vehicle MOTA 0.485 -> 0.531, but KITTI vehicle HOTA 0.504 ->
# 0.483, MOTP 0.36 -> 0.46 m and speed RMSE 0.455 -> 0.488 m/s (under their thresholds).
# Then unknown-class fragments inside a still vehicle track's box became hits for it
# (vehicle_unknown_views): scenario vehicle MOTA 0.450 -> 0.462, HOTA 0.545 -> 0.641, IDS 21 ->
# 8, vehicle speed RMSE 0.271 -> 0.217 m/s; KITTI MOTA 0.531 -> 0.515, HOTA 0.483 -> 0.516.
# Scenario HOTA / IDS and vehicle speed thresholds tightened.
# Then two unknown fragments started joining when no larger than a car (join_unknown_fragments):
# scenario vehicle MOTA 0.462 -> 0.471, parked split 0.247 -> 0.212 (a ceiling added); detection
# recall 0.813 -> 0.801 (over its threshold); KITTI unchanged.
# Then a vehicle box needed a base (vehicle_min_base_fraction 0.3: roadside trees seen as trunk
# plus canopy underside had passed as cars): scenario vehicle MOTA 0.471 -> 0.649, HOTA 0.643
# -> 0.692, FP frames 1211 -> 493; KITTI vehicle MOTA 0.515 -> 0.592, HOTA 0.516 -> 0.531.
# Vehicle MOTA / HOTA thresholds raised on both.
# Then a moving vehicle's partial view stopped setting its heading and size: KITTI vehicle HOTA
# 0.531 -> 0.545, MOTP 0.448 -> 0.421 m; scenario IDS 7 -> 8; other figures within 0.01.
# Then a vehicle size floor (vehicle_min_length / _width), cyclists reported only once they have
# moved (cyclist_min_travel) and lost still vehicle tracks revived with their id (lost_max_age):
# scenario vehicle MOTA 0.649 -> 0.666, HOTA 0.692 -> 0.728, IDS 8 -> 4, cyclist HOTA 0.170 ->
# 0.467, parked speed p95 0.073 -> 0.091 (under its threshold); KITTI cyclist HOTA 0.426 -> 0.699,
# vehicles unchanged. Scenario MOTA / HOTA / IDS and both cyclist thresholds tightened.
# Then a car seen end-on became a car along the viewing ray (end_face_as_car): KITTI vehicle
# MOTA 0.592 -> 0.694, HOTA 0.545 -> 0.574 (MOTP 0.42 -> 0.48 m); scenario MOTA 0.666 -> 0.680,
# HOTA 0.728 -> 0.737. Vehicle MOTA / HOTA thresholds raised on both.
# Then lost moving vehicle tracks were revived at their prediction (lost_moving_max_age):
# scenario MOTA 0.680 -> 0.690, HOTA 0.737 -> 0.743, IDS 4 -> 3; KITTI unchanged.
# Then small unknown fragments beside a vehicle box joined its cluster (absorb_margin): parked
# split 0.212 -> 0.176, tracking unchanged. Split ceiling tightened.
# Then joined fragments may be end faces and vehicles need 0.25 m of points: scenario MOTA 0.690
# -> 0.692, HOTA 0.743 -> 0.744, IDS 3 -> 4; KITTI unchanged. Standing boxes on the ground grid
# (use_ground_grid) would break the parked speed and split ceilings (0.136, 0.216): left off.
# Then moving tracks gate at least 1 m (min_gate_distance): scenario and KITTI vehicles
# unchanged; KITTI cyclist HOTA 0.709 -> 0.752, its all-track yaw-rate RMSE 0.112 -> 0.149
# (under 0.16). Cyclist HOTA threshold raised.
# Then a car's box is at most 2.1 m tall (was 2.4): KITTI vehicle MOTA 0.694 -> 0.852 (0.714 ->
# 0.878 within 40 m), HOTA 0.576 -> 0.614 (a 2.2 m tall clutter object was a car track);
# scenario MOTA 0.692 -> 0.695, HOTA 0.744 -> 0.746, IDS 4 -> 3, parked speed p95 0.079 -> 0.063.
# KITTI vehicle MOTA / HOTA and the 40 m MOTA thresholds raised.
# Then (sixth session) lost tracks stopped taking live tracks' views, moving tracks took their own
# partial views outside the gate anchored on the box's sensor-facing corner, maneuver_accel_scale
# 3 -> 5, and boxes stand on the ground grid (use_ground_grid, grid_stride 3) with fragment gaps
# of 0.06 x range: scenario MOTA / HOTA / IDS 0.695 / 0.746 / 3 -> 0.754 / 0.759 / 2, parked
# split 0.178 -> 0.173, parked speed p95 0.063 -> 0.091 (under 0.1); KITTI 0.852 / 0.614 ->
# 0.903 / 0.658 (40 m 0.878 -> 0.931), velocity RMSE 0.772 -> 0.784 (under 0.8). Vehicle MOTA /
# HOTA thresholds raised on both, the 40 m one too. Then a CUSUM of the along-heading innovation
# became a manoeuvre too (maneuver_cusum 4): scenario vehicle speed RMSE 0.225 -> 0.209, parked
# p95 0.091 -> 0.093; KITTI HOTA 0.658 -> 0.663.
# Then (seventh session) the clustering's scan-line join: scenario MOTA / HOTA / IDS 0.754 /
# 0.759 / 2 -> 0.759 / 0.769 / 5 (cars hidden behind a passing truck are detected again, under
# a new id), parked split 0.173 -> 0.055, pedestrian HOTA 0.392 -> 0.433; KITTI HOTA 0.663 ->
# 0.689, velocity RMSE 0.784 -> 0.723. Scenario HOTA, KITTI HOTA, the split and velocity
# ceilings tightened, a scenario pedestrian HOTA floor added. Then two unknown fragments joined
# whatever their height: split 0.055 -> 0.050; ceiling 0.06. Then still tracks coasted 15
# sweeps (was 10): scenario MOTA / HOTA / IDS 0.759 / 0.769 / 5 -> 0.771 / 0.785 / 4; KITTI
# 0.903 / 0.689 / 1 -> 0.918 / 0.704 / 0 (40 m 0.931 -> 0.947). Vehicle MOTA / HOTA raised on
# both, the 40 m one too.
# Then (tenth to thirteenth sessions) the off-road check, early confirmation on the map, the
# 80 m grazing sides, the ground fallback and the truck rules: scenario vehicle MOTA / HOTA
# 0.771 / 0.785 -> 0.907 / 0.853, pedestrian MOTA / HOTA 0.461 / 0.476 -> 0.556 / 0.496.
# Those four thresholds raised, with room for a few tracks' worth of change. Twenty-fourth
# session: vehicle MOTA / HOTA 0.921 / 0.866, vehicle speed RMSE 0.246 -> 0.196 m/s (the lone
# cars' speed test); the MOTA floor is issue 7's 0.90, the speed ceiling 0.25 -> 0.22.
# Thirtieth session: far boxes of any class but pedestrians take slivers within a margin grown
# with range (absorb_far_min_range, absorb_margin_range_factor): parked split 0.039 -> 0.031,
# tracking unchanged. Split ceiling 0.06 -> 0.04.
SCENARIO_MIN = {"detection.recall": 0.78, "detection.precision": 0.22, "ground.f1": 0.96,
                "ground.precision": 0.94, "ground.recall": 0.97,
                "tracking.vehicle.MOTA": 0.90, "tracking.vehicle.HOTA": 0.83, "tracking.cyclist.HOTA": 0.40,
                "tracking.pedestrian.HOTA": 0.47, "tracking.pedestrian.MOTA": 0.50,
                "detection_targets.road_user_recall_30pts": 0.97}
SCENARIO_MAX = {"detection.heading_err_deg_median": 2.0, "state.speed_rmse": 0.33, "state.velocity_rmse": 0.36,
                "state.yaw_rate_rmse": 0.17, "state.vehicle_speed_rmse": 0.22, "state.vehicle_yaw_rate_rmse": 0.08,
                "state.moving_vehicle_yaw_err_deg_median": 1.0, "state.parked_vehicle_speed_p95": 0.1,
                "tracking.vehicle.IDS": 5, "detection_targets.parked_split_rate": 0.04}
# hilly_street with its hedges (fourteenth session): hedge split rate 0.381 without the line
# joins, 0.128 with them; vehicle MOTA / HOTA 0.824 / 0.784, speed RMSE 0.299. Fifteenth
# session: speed RMSE 0.270 with the misfit views, so its ceiling is issue 7's target, 0.3.
# Sixteenth session: hedge split 0.128 -> 0.044 with the line joins' stubs and 8 m gaps, so its
# ceiling is issue 6's target, 0.05. Seventeenth session: vehicle MOTA / HOTA 0.824 / 0.784 ->
# 0.844 / 0.791 with the road boxes (road_boxes_as_cars); the MOTA floor raised 0.80 -> 0.82.
# Eighteenth session: 0.876 / 0.818 with the 2-hit confirmation of a lone car on the map
# (map_alone_hits) and the ground's continuity along a climb; floors raised to 0.85 / 0.79.
# Twenty-second session: 0.890 / 0.828 with the truck faces, the far end faces and the pole
# split; floors raised to 0.87 / 0.81.
# Twenty-fourth session: 0.903 / 0.845 / 2 IDS of 41 GT tracks, speed RMSE 0.220, with the
# tentative map cars' misses, the parked vans, the merged views, the lone cars' speed test and
# the still duplicates; the floors are issue 7's targets now: MOTA 0.90, IDS <= 1 per 10 GT tracks.
# Thirtieth session: parked split 0.037 -> 0.023 with the far boxes' slivers; a ceiling of 0.035.
HILLY_MIN = {"tracking.vehicle.MOTA": 0.90, "tracking.vehicle.HOTA": 0.83}
HILLY_MAX = {"detection_targets.hedge_split_rate": 0.05, "detection_targets.parked_split_rate": 0.035,
             "state.vehicle_speed_rmse": 0.30,
             "state.parked_vehicle_speed_p95": 0.1, "tracking.vehicle.IDS": 4}
# multi_lane and crowded_pedestrian (nineteenth session). multi_lane's 20 s bag: vehicle MOTA /
# HOTA / IDS 0.977 / 0.902 / 0, vehicle speed RMSE 0.281 m/s (issue 7's ceiling, 0.3), yaw-rate
# RMSE 0.016 rad/s. crowded_pedestrian's only vehicle, a bus, comes within 50 m at 19.1 s: on
# the 20 s bag its MOTA is over 9 frames (3 missed before its track is confirmed, 0.667), so the
# test runs that preset for 30 s: vehicle MOTA / HOTA 0.970 / 0.820 (100 frames, the same 3
# missed), bus speed RMSE 0.066 m/s, pedestrian MOTA / HOTA 0.650 / 0.573, cyclist MOTA 0.757,
# road-user recall 0.966 (issue 6's 0.95), ground F1 0.982 (issue 5's 0.97). Twenty-first
# session: the range-grown scan-line step makes the far bus one cluster, a truck track as it
# enters the 50 m range: vehicle MOTA / HOTA 1.000 / 0.892 on the 30 s bag; floors 0.95 / 0.85.
MULTI_LANE_MIN = {"tracking.vehicle.MOTA": 0.95, "tracking.vehicle.HOTA": 0.88,
                  "detection_targets.road_user_recall_30pts": 0.97, "ground.f1": 0.97}
MULTI_LANE_MAX = {"tracking.vehicle.IDS": 1, "state.vehicle_speed_rmse": 0.30, "state.vehicle_yaw_rate_rmse": 0.1,
                  "state.moving_vehicle_yaw_err_deg_median": 5.0}
CROWDED_MIN = {"tracking.vehicle.MOTA": 0.95, "tracking.vehicle.HOTA": 0.85, "tracking.pedestrian.MOTA": 0.60,
               "tracking.pedestrian.HOTA": 0.52, "tracking.cyclist.MOTA": 0.65,
               "detection_targets.road_user_recall_30pts": 0.95, "ground.f1": 0.97}
CROWDED_MAX = {"tracking.vehicle.IDS": 0, "state.vehicle_speed_rmse": 0.30, "state.vehicle_yaw_rate_rmse": 0.1}
KITTI_MIN = {"detection.recall": 0.85, "detection.precision": 0.045, "tracking.vehicle.MOTA": 0.89,
             "tracking.vehicle.HOTA": 0.68, "tracking.cyclist.HOTA": 0.70,
             "detection_targets.vehicle_recall_40m": 0.97,
             "ground.object_points_kept": 0.99}  # issue 5 target; first measured 0.9958
KITTI_40M_MIN = {"tracking.vehicle.MOTA": 0.92}  # issue 7's target 0.7; first met at 0.714, now 0.947
KITTI_MAX = {"detection.heading_err_deg_median": 6.0, "state.speed_rmse": 0.5, "state.velocity_rmse": 0.76,
             "state.yaw_rate_rmse": 0.16, "state.vehicle_yaw_rate_rmse": 0.14, "tracking.vehicle.IDS": 2}


def make_scenario_exe():
    """The built make_scenario of the sourced workspace."""
    exe = built_tool("make_scenario")
    if not exe:
        raise AssertionError("make_scenario not found under CMAKE_PREFIX_PATH: source the workspace")
    return exe


def get(d, dotted):
    for k in dotted.split("."):
        d = d[k]
    return d


def evaluate(args, out):
    if not os.path.exists(VENV_PY):
        subprocess.check_call(["bash", os.path.join(ROOT, "scripts", "setup_venv.sh")])
    p = subprocess.run([VENV_PY, os.path.join(ROOT, "scripts", "evaluate.py"), "--out", out] + args,
                       stdout=subprocess.PIPE, text=True)
    print(p.stdout)
    assert p.returncode == 0, "evaluate.py exited %d" % p.returncode
    return json.loads(p.stdout.strip().splitlines()[-1])


class EvalRegression(unittest.TestCase):
    def check(self, r, mins, maxs):
        self.assertGreater(r["frames_in"] or 0, 0)
        for k, v in mins.items():
            self.assertIsNotNone(get(r, k), k)
            self.assertGreaterEqual(get(r, k), v, k)
        for k, v in maxs.items():
            self.assertIsNotNone(get(r, k), k)
            self.assertLessEqual(get(r, k), v, k)
        self.assertEqual(r["frames_out"], r["frames_in"], "every sweep in must give one tracks message out")

    def evaluate_preset(self, preset, duration=20):
        """The preset's bag (seed 1, no camera, 20 s unless told) in a temporary folder,
        evaluated: the result, the folder and the bag."""
        tmp = tempfile.mkdtemp(prefix="eval_%s_" % preset)
        self.addCleanup(shutil.rmtree, tmp, True)
        bag = os.path.join(tmp, "%s-1.bag" % preset)
        subprocess.check_call([make_scenario_exe(), "--preset", preset,
                               "--seed", "1", "--duration", str(duration), "--no-camera", "--out", bag])
        return evaluate(["--bag", bag], os.path.join(tmp, "eval")), tmp, bag

    def test_default_scenario(self):
        r, tmp, bag = self.evaluate_preset("urban_intersection")
        self.check(r, SCENARIO_MIN, SCENARIO_MAX)
        # same bag -> same numbers (re-scoring the recorded run)
        r2 = evaluate(["--bag", bag, "--score-only", os.path.join(tmp, "eval", "pipeline_output.bag")],
                      os.path.join(tmp, "rescore"))
        self.assertEqual(r, r2)

    def test_hilly_street_hedges(self):
        r, _, _ = self.evaluate_preset("hilly_street")
        self.check(r, HILLY_MIN, HILLY_MAX)
        self.assertGreaterEqual(r["detection_targets"]["hedge_objects"], 10)

    def test_multi_lane(self):
        r, _, _ = self.evaluate_preset("multi_lane")
        self.check(r, MULTI_LANE_MIN, MULTI_LANE_MAX)

    def test_crowded_pedestrian_30s(self):
        r, _, _ = self.evaluate_preset("crowded_pedestrian", duration=30)
        self.check(r, CROWDED_MIN, CROWDED_MAX)

    def test_kitti_split(self):
        if not os.path.isdir(SHARED_KITTI):
            self.skipTest("%s absent: KITTI regression skipped" % SHARED_KITTI)
        tmp = tempfile.mkdtemp(prefix="eval_kitti_")
        self.addCleanup(shutil.rmtree, tmp, True)
        r = evaluate(["--kitti", SHARED_KITTI, "--seq", "0000"], tmp)
        self.check(r, KITTI_MIN, KITTI_MAX)
        # The tracker issue's KITTI target, in its own region: camera field of view, within 40 m.
        r40 = evaluate(["--kitti", SHARED_KITTI, "--seq", "0000", "--range", "40",
                        "--score-only", os.path.join(tmp, "pipeline_output.bag")], os.path.join(tmp, "r40"))
        self.check(r40, KITTI_40M_MIN, {})


if __name__ == "__main__":
    import rostest
    rostest.rosrun("lidar_tracking", "eval_regression", EvalRegression, sys.argv)
