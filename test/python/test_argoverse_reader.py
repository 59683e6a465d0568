"""Argoverse 1 reader on a hand-made log."""
import json
import math
import os

import numpy as np
import pytest

from lidar_tracking_eval import argoverse
from lidar_tracking_eval.errors import InputError


def make_log(root, calib=True, truncate=False):
    for d in ("lidar", "poses", "per_sweep_annotations_amodal"):
        os.makedirs(os.path.join(root, d), exist_ok=True)
    if calib:
        with open(os.path.join(root, "vehicle_calibration_info.json"), "w") as f:
            json.dump({"vehicle_SE3_up_lidar_": {"rotation": {"coefficients": [1, 0, 0, 0]},
                                                 "translation": [1.0, 0.0, 2.0]}, "camera_data_": []}, f)
    for k, ts in enumerate((100, 100000100)):
        hdr = ("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
               "property float z\nproperty uchar intensity\nproperty ushort laser_number\nend_header\n").encode()
        body = np.zeros(2, np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("i", "u1"), ("l", "<u2")]))
        body["x"], body["z"], body["l"] = [5, 6], [0.5, 0.5], [3, 4]
        data = body.tobytes()[:7] if truncate and k == 1 else body.tobytes()
        with open(os.path.join(root, "lidar/PC_%d.ply" % ts), "wb") as f:
            f.write(hdr + data)
        # ego yawed 90 deg in the city, moving 1 m along city y per sweep
        q = [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]
        with open(os.path.join(root, "poses/city_SE3_egovehicle_%d.json" % ts), "w") as f:
            json.dump({"rotation": q, "translation": [10, float(k), 0]}, f)
        with open(os.path.join(root, "per_sweep_annotations_amodal/tracked_object_labels_%d.json" % ts), "w") as f:
            json.dump([{"center": {"x": 5, "y": 0, "z": 1}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1},
                        "length": 4, "width": 2, "height": 1.5, "track_label_uuid": "abc-uuid",
                        "timestamp": ts, "label_class": "PEDESTRIAN"}], f)
    return root


def test_argoverse_log(tmp_path):
    seq = argoverse.read_log(make_log(str(tmp_path)))
    assert len(seq.frames) == 2
    assert seq.frames[1].stamp - seq.frames[0].stamp == pytest.approx(0.1)
    b = seq.frames[0].boxes[0]
    assert (b.x, b.y, b.z) == pytest.approx((4.0, 0.0, -1.0))  # in the lidar frame (1, 0, 2) above base
    assert b.label == 5 and b.track_id == argoverse.uuid_to_id("abc-uuid")
    # odom = egovehicle of sweep 0: 1 m along city y = 1 m along ego -x... (ego x points to city y)
    assert seq.frames[1].T_odom_base[:3, 3] == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)
    pts = seq.frames[0].load_points()
    assert list(pts["ring"]) == [3, 4] and pts["x"][0] == pytest.approx(4.0) and pts["z"][0] == pytest.approx(-1.5)


def test_argoverse_missing_calib(tmp_path):
    with pytest.raises(InputError, match="vehicle_calibration_info.json: file missing"):
        argoverse.read_log(make_log(str(tmp_path), calib=False))


def test_argoverse_truncated_ply(tmp_path):
    seq = argoverse.read_log(make_log(str(tmp_path), truncate=True))
    with pytest.raises(InputError, match="PC_100000100.ply: truncated PLY"):
        seq.frames[1].load_points()


def test_shared_fixture():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data",
                        "argoverse1_format", "tracking", "1")
    if not os.path.isdir(root):
        pytest.skip("../shared/data/argoverse1_format absent")
    seq = argoverse.read_log(root)
    assert len(seq.frames) == 3 and len(seq.frames[0].boxes) == 2
    assert len(seq.frames[0].load_points()) == 10
