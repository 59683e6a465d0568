"""scripts/camera_check.py on real and simulated data: KITTI labelled 3D boxes projected through
the calibration land on the labels' own 2D boxes; simulated ground-truth boxes projected through
tf + CameraInfo cover the rendered instance masks, and the mask filter logic keeps the object
points in view while dropping most static structure."""
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CHECK = os.path.join(ROOT, "scripts", "camera_check.py")
KITTI = os.environ.get("LT_KITTI_DIR", os.path.join(ROOT, "..", "shared", "data", "kitti_tracking_0000"))


def run_check(args):
    p = subprocess.run([sys.executable, CHECK] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_kitti_boxes_land_on_their_2d_labels():
    if not os.path.isdir(os.path.join(KITTI, "label_02")):
        pytest.skip("KITTI split not found at %s (set LT_KITTI_DIR)" % KITTI)
    r = run_check(["--kitti", KITTI])["kitti"]
    assert r["boxes"] > 300  # 331 non-DontCare labels in frames 0-109
    assert r["corner_error_px"]["mean"] < 3.0, r
    assert r["corner_error_px"]["median"] < 1.5, r
    assert r["corner_error_px_unoccluded_untruncated"]["mean"] < 2.5, r


def test_simulator_boxes_cover_masks_and_mask_filter_keeps_objects(tmp_path, make_scenario_exe):
    bag = tmp_path / "urban.bag"
    p = subprocess.run([make_scenario_exe, "--preset", "urban_intersection", "--seed", "1", "--duration", "2",
                        "--out", str(bag)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    r = run_check(["--bag", str(bag)])["simulator"]
    assert r["frames"] == 20
    iou = r["iou_unoccluded"]
    assert iou["n"] >= 30, r
    # A box is a little larger than the object's silhouette (wheels inset from the corners and
    # round, a narrower cabin), so single boxes may fall below 0.9; the projection itself is
    # checked by the masks lying inside the boxes and the left / right sides agreeing to half
    # a pixel (the bottom is the wheels' contact, inside the box's nearest corner).
    assert iou["mean"] >= 0.9, iou
    assert iou["median"] >= 0.9, iou
    assert iou["min"] >= 0.8, iou
    assert r["iou_unoccluded_by_class"]["car"]["mean"] >= 0.92, r["iou_unoccluded_by_class"]
    assert r["mask_inside_box_unoccluded"]["min"] >= 0.99, r
    # Every counted box falls in one view-angle bin of its class.
    views = r["iou_unoccluded_by_class_view"]
    for cls, st in r["iou_unoccluded_by_class"].items():
        assert sum(v["n"] for v in views[cls].values()) == st["n"], (cls, views[cls])
    for side in ("left", "right"):
        assert abs(r["side_offset_px_unoccluded"][side]) <= 0.5, r["side_offset_px_unoccluded"]
    assert abs(r["side_offset_px_unoccluded"]["top"]) <= 1.0, r["side_offset_px_unoccluded"]
    assert r["survival"]["object"] >= 0.95, r["survival"]
    assert r["survival"]["static"] <= 0.4, r["survival"]
