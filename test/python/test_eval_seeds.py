"""eval_seeds.py's summary: the worst bag for every issue-7 target, and whether every bag meets it."""
import os
import subprocess
import sys

from eval_seeds import TARGETS, row_of, worst

EVAL_SEEDS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "eval_seeds.py")


def fake_row(mota, ids, gt_tracks, speed=0.2, heading=0.3, yaw_rate=0.05, parked=0.0):
    result = {"tracking": {"vehicle": {"MOTA": mota, "HOTA": 0.8, "IDS": ids}},
              "state": {"vehicle_speed_rmse": speed, "moving_vehicle_yaw_err_deg_median": heading,
                        "vehicle_yaw_rate_rmse": yaw_rate, "parked_vehicle_speed_p95": parked}}
    details = {"tracking": {"vehicle": {"GT_IDS": gt_tracks, "FP": 1, "FN": 2, "GT": 100}}}
    return row_of(result, details)


def test_row_counts_ids_per_ten_gt_tracks():
    r = fake_row(0.95, 3, 30)
    assert r["ids_per_10"] == 1.0 and r["gt_tracks"] == 30 and (r["fp"], r["fn"], r["gt"]) == (1, 2, 100)
    assert fake_row(0.95, 0, 0)["ids_per_10"] is None  # no GT track: no ratio


def test_worst_bag_decides_each_target():
    rows = {"a-1": fake_row(0.93, 1, 40), "a-2": fake_row(0.89, 5, 31, speed=0.28), "b-1": fake_row(1.0, 0, 1)}
    w = worst(rows)
    assert w["mota"] == {"target": "vehicle MOTA >= 0.90", "worst": 0.89, "bag": "a-2", "met": False}
    assert w["ids_per_10"]["bag"] == "a-2" and w["ids_per_10"]["met"] is False  # 5 of 31
    assert w["speed_rmse"]["worst"] == 0.28 and w["speed_rmse"]["met"] is True
    rows["a-2"] = fake_row(0.90, 3, 31)  # at the limits: met (3 of 31 is 0.97 per 10)
    w = worst(rows)
    assert w["mota"]["met"] is True and w["ids_per_10"]["met"] is True
    assert len(w) == len(TARGETS)


def test_missing_figures_do_not_count():
    rows = {"m-1": fake_row(0.97, 0, 10, parked=None), "m-2": fake_row(0.98, 0, 10, parked=None)}
    w = worst(rows)
    assert w["parked_p95"] == {"target": "parked-car speed p95 < 0.2 m/s", "worst": None, "bag": None, "met": None}
    rows["u-1"] = fake_row(0.92, 1, 44, parked=0.2)  # p95 must stay under 0.2
    assert worst(rows)["parked_p95"]["met"] is False


def test_bad_seeds_are_refused():
    p = subprocess.run([sys.executable, EVAL_SEEDS, "--seeds", "1,x", "--out", "/tmp/never"], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 2 and "comma-separated integers" in p.stderr
