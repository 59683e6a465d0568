"""Metric plumbing on hand-made sequences with known CLEAR MOT numbers."""
import math

import pytest

from lidar_tracking_eval import metrics
from lidar_tracking_eval.matching import Matcher, bev_iou

pytest.importorskip("motmetrics")
pytest.importorskip("trackeval")


def obj(i, x, y, label=1, **kw):
    o = {"id": i, "label": label, "x": x, "y": y, "z": 0.0, "yaw": 0.0, "l": 4.0, "w": 2.0, "h": 1.5,
         "care": True, "in_region": True, "dont_care": False, "range": math.hypot(x, y),
         "vx": 1.0, "vy": 0.0, "state": 1, "has_yaw_rate": False, "yaw_rate": 0.0, "state_valid": True}
    o.update(kw)
    return o


def test_perfect_tracking():
    gt = [[obj(1, k, 0), obj(2, k, 10)] for k in range(5)]
    trk = [[obj(11, k + 0.5, 0), obj(12, k, 10)] for k in range(5)]
    r = metrics.mot_metrics(gt, trk, Matcher("distance", 2.0), metrics.GROUPS["vehicle"])
    assert r["MOTA"] == pytest.approx(1.0) and r["IDS"] == 0 and r["MT"] == 2
    assert r["MOTP"] == pytest.approx(0.25)  # mean of 0.5 and 0 m
    assert 0.5 < r["HOTA"] <= 1.0


def test_id_switch_miss_and_false_positive():
    # 2 GT x 4 frames = 8; track of GT 1 changes id at frame 2 (1 IDS), GT 2 missed in frame 3
    # (1 FN), a false positive far away in frame 0 (1 FP): MOTA = 1 - 3/8
    gt = [[obj(1, k, 0), obj(2, k, 10)] for k in range(4)]
    trk = [[obj(11 if k < 2 else 13, k, 0)] + ([obj(12, k, 10)] if k != 3 else []) for k in range(4)]
    trk[0].append(obj(99, 30, 30))
    r = metrics.mot_metrics(gt, trk, Matcher("distance", 2.0), None)
    assert (r["IDS"], r["FN"], r["FP"], r["GT"]) == (1, 1, 1, 8)
    assert r["MOTA"] == pytest.approx(1 - 3 / 8)


def test_ignored_regions_and_classes():
    # track near an ignored GT (out of range / DontCare) is dropped, not counted as FP;
    # a pedestrian GT and track do not count in the vehicle group
    gt = [[obj(1, 0, 0), obj(2, 20, 0, care=False), obj(3, 5, 5, label=5)]]
    trk = [[obj(11, 0, 0), obj(12, 20.5, 0), obj(13, 40, 0, dont_care=True), obj(14, 5, 5, label=5)]]
    r = metrics.mot_metrics(gt, trk, Matcher("distance", 2.0), metrics.GROUPS["vehicle"])
    assert (r["FP"], r["FN"], r["GT"]) == (0, 0, 1)
    assert metrics.mot_metrics(gt, trk, Matcher("distance", 2.0), metrics.GROUPS["cyclist"]) is None


def test_bev_iou():
    a = obj(1, 0, 0)
    assert bev_iou(a, obj(2, 0, 0)) == pytest.approx(1.0)
    assert bev_iou(a, obj(2, 2, 0)) == pytest.approx(4 / 12)  # half overlap: 4 / (8 + 8 - 4)
    assert bev_iou(a, obj(2, 0, 0, yaw=math.pi / 2)) == pytest.approx(4 / 12)  # 2x2 cross
    r = metrics.mot_metrics([[a]], [[obj(2, 2, 0)]], Matcher("iou", 0.25), None)
    assert r["MOTA"] == pytest.approx(1.0) and r["MOTP"] == pytest.approx(1 / 3)


def test_detection_and_state_and_ground():
    gt = [[obj(1, 0, 0, yaw=0.1)], [obj(1, 1, 0, yaw=0.1)]]
    det = [[obj(5, 0.5, 0, yaw=0.1 + math.pi)], [obj(6, 5, 0)]]
    d, _ = metrics.detection_metrics(gt, det, 1.0)
    assert d["recall"] == pytest.approx(0.5) and d["precision"] == pytest.approx(0.5)
    assert d["heading_err_deg_median"] == pytest.approx(0.0, abs=1e-6)  # 180 deg flip ignored
    trk = [[obj(11, 0, 0, vx=2.0, yaw=0.2)], [obj(11, 1, 0, vx=1.0, vy=1.0, state=0)]]
    s, _ = metrics.state_metrics(gt, trk, Matcher("distance", 2.0))
    assert s["speed_rmse"] == pytest.approx(1.0) and s["velocity_rmse"] == pytest.approx(1.0)
    assert s["yaw_err_deg_median"] == pytest.approx(math.degrees(0.1)) and s["yaw_rate_rmse"] is None
    g = metrics.ground_metrics([{"points_ground": (90, 10, 5), "points_nonground": (30, 200, 0)}])
    assert g["precision"] == pytest.approx(0.9) and g["recall"] == pytest.approx(0.75)
    assert g["f1"] == pytest.approx(2 * 0.9 * 0.75 / 1.65)


def test_object_points_kept():
    # Object 1001's box bottom at z = -1.7: bins at -1.45 m and below are within 0.3 m (skipped);
    # above: 40 non-ground + 10 ground (at -1.0 m). Object 1002 has no box in this sweep: skipped.
    counts = [{"points_nonground": (0, 0, 0, {"1001": [[-170, 5], [-145, 7], [-100, 30], [0, 10]], "1002": [[0, 9]]}),
               "points_ground": (0, 0, 0, {"1001": [[-171, 50], [-100, 10]]})},
              {"points_nonground": (0, 0, 0), "points_ground": None}]  # old 3-tuples: no heights
    r = metrics.object_points_kept(counts, [{1001: -1.7}, {1001: -1.7}])
    assert r["object_points_above"] == 50 and r["object_points_kept"] == pytest.approx(0.8)
    assert metrics.object_points_kept(counts, [{}, {}])["object_points_kept"] is None


def test_vehicle_state_and_detection_targets():
    # A moving car (speed error 0.5, yaw-rate error 0.1) and a walking pedestrian (speed error
    # 1.0, yaw-rate error 0.5): the vehicle-only figures see the car alone. A parked car reports
    # 0.05 m/s. Heading of the moving car is off by 0.2 rad, full circle.
    gt = [[obj(1, 0, 0, vx=10.0, has_yaw_rate=True, yaw_rate=0.0, hits=100),
           obj(2, 10, 10, label=5, vx=1.0, has_yaw_rate=True, yaw_rate=0.0, hits=100),
           obj(3, -10, 5, vx=0.0, has_yaw_rate=True, hits=100)]]
    trk = [[obj(11, 0, 0, vx=10.5, yaw=0.2, has_yaw_rate=True, yaw_rate=0.1),
            obj(12, 10, 10, label=5, vx=2.0, has_yaw_rate=True, yaw_rate=0.5),
            obj(13, -10, 5, vx=0.05, has_yaw_rate=True)]]
    s, _ = metrics.state_metrics(gt, trk, Matcher("distance", 2.0))
    assert s["vehicle_speed_rmse"] == pytest.approx(math.sqrt((0.5 ** 2 + 0.05 ** 2) / 2))
    assert s["vehicle_yaw_rate_rmse"] == pytest.approx(math.sqrt(0.1 ** 2 / 2))
    assert s["speed_rmse"] > s["vehicle_speed_rmse"]
    assert s["moving_vehicle_yaw_err_deg_median"] == pytest.approx(math.degrees(0.2))
    assert s["parked_vehicle_speed_median"] == pytest.approx(0.05)
    # Detection targets: the parked car split into two detections on its footprint; the moving
    # car detected as unknown (counts for recall, not as a vehicle); the pedestrian missed.
    det = [[obj(21, 0.3, 0, label=0), obj(22, -11.0, 5), obj(23, -9.0, 5, label=0)]]
    dt = metrics.detection_targets(gt, det)
    assert dt["vehicle_recall_40m"] == pytest.approx(1.0)
    assert dt["vehicle_recall_40m_as_vehicle"] == pytest.approx(0.5)
    assert dt["parked_split_rate"] == pytest.approx(1.0)
    gt[0][2]["hits"] = 10  # below the 30 points of the split statistic
    assert metrics.detection_targets(gt, det)["parked_split_rate"] is None
    assert "hedge_split_rate" not in dt  # no static ground truth, no hedge figures


def test_hedge_split_rates():
    # A 12 m hedge along x, seen in 20 sweeps: whole in 15, in two pieces in 4, in three in one.
    # A second hedge seen in 5 sweeps only counts for the rate, not as an object; one sweep with
    # 20 points does not count at all.
    hedge = lambda i, x, hits=200: obj(i, x, 8.0, label=0, l=12.0, w=0.8, vx=0.0, hits=hits)
    static = [[hedge(0, 0.0)] for _ in range(20)] + [[hedge(1, 40.0)] for _ in range(5)] + [[hedge(0, 0.0, hits=20)]]
    whole = [obj(30, 0.2, 8.1, label=0)]
    two = [obj(30, -3.0, 8.0, label=0), obj(31, 3.5, 8.2, label=1)]
    three = two + [obj(32, 5.9, 8.0, label=0)]
    det = [whole] * 15 + [two] * 4 + [three] + [[obj(33, 38.0, 8.0), obj(34, 43.0, 8.0)]] * 5 + [two]
    dt = metrics.detection_targets([[] for _ in static], det, frames_static=static)
    assert dt["hedge_split_rate"] == pytest.approx(10 / 25)
    assert dt["hedge_split_worst_object"] == pytest.approx(5 / 20)
    assert dt["hedge_objects"] == 1 and dt["hedge_objects_over_5pct"] == 1
    # A detection beside the hedge (more than 0.3 m off its footprint) is not on it.
    det[15] = [obj(30, -3.0, 8.0, label=0), obj(31, 3.5, 9.8, label=1)]
    assert metrics.detection_targets([[] for _ in static], det, frames_static=static)["hedge_split_rate"] == \
        pytest.approx(9 / 25)
