"""KITTI reader on tiny hand-made sequences: conversion maths and every malformed case."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from lidar_tracking_eval import kitti
from lidar_tracking_eval.errors import InputError

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts")
# Velodyne -> camera: x_cam = -y_velo, y_cam = -z_velo, z_cam = x_velo, lidar 0.27 m behind.
TR = "0 -1 0 0  0 0 -1 0  1 0 0 -0.27"
CALIB = ("P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
         "P2: 700 0 600 35 0 700 180 0 0 0 1 0\nP3: 700 0 600 -340 0 700 180 0 0 0 1 0\n"
         "R_rect 1 0 0 0 1 0 0 0 1\nTr_velo_cam %s\nTr_imu_velo 1 0 0 0 0 1 0 0 0 0 1 0\n" % TR)
LABEL = "%d 7 Car 0 0 0 100 100 200 200 1.5 1.8 4.0 2.0 1.0 10.0 0.0\n"
IDENT = "1 0 0 0 0 1 0 0 0 0 1 0\n"


def make_seq(root, n=3, calib=CALIB, labels=None, poses=None, sizes=None):
    for d in ("velodyne/0000", "label_02", "calib", "poses"):
        os.makedirs(os.path.join(root, d), exist_ok=True)
    pts = np.array([[10, 0, -1.7, 0.5], [0, 10, -1.7, 0.5], [-10, 0, -1.7, 0.5], [0, -10, -1.7, 0.5]], np.float32)
    for k in range(n):
        data = np.tile(pts, (2, 1)).tobytes()
        if sizes and k in sizes:
            data = data[:sizes[k]]
        with open(os.path.join(root, "velodyne/0000/%06d.bin" % k), "wb") as f:
            f.write(data)
    if calib is not None:
        with open(os.path.join(root, "calib/0000.txt"), "w") as f:
            f.write(calib)
    with open(os.path.join(root, "label_02/0000.txt"), "w") as f:
        f.write(labels if labels is not None else "".join(LABEL % k for k in range(n)))
    with open(os.path.join(root, "poses/0000.txt"), "w") as f:
        # the camera drives 1 m per frame along its z axis (= forward)
        f.write(poses if poses is not None else "".join("1 0 0 0 0 1 0 0 0 0 1 %d\n" % k for k in range(n)))
    return root


def test_label_box_to_velodyne(tmp_path):
    seq = kitti.read_sequence(make_seq(str(tmp_path)))
    b = seq.frames[0].boxes[0]
    # camera (2, 1, 10), centre 0.75 up -> camera (2, 0.25, 10) -> velo (10 + 0.27, -2, -0.25)
    assert (b.x, b.y, b.z) == pytest.approx((10.27, -2.0, -0.25))
    # ry = 0: heading along camera +x = velodyne -y, yaw = -pi/2 (= -ry - pi/2)
    assert b.yaw == pytest.approx(-math.pi / 2)
    assert (b.length, b.width, b.height, b.label, b.track_id) == (4.0, 1.8, 1.5, 1, 7)


def test_poses_to_base_frame(tmp_path):
    seq = kitti.read_sequence(make_seq(str(tmp_path)), sensor_height=1.73)
    T = seq.frames[2].T_odom_base
    # 2 m along camera z = 2 m along velodyne x; base_link shares the lidar axes
    assert T[:3, 3] == pytest.approx([2.0, 0.0, 0.0], abs=1e-9)
    assert T[:3, :3] == pytest.approx(np.eye(3))
    assert seq.T_base_lidar[2, 3] == pytest.approx(1.73)
    assert seq.frames[1].stamp - seq.frames[0].stamp == pytest.approx(0.1)
    # camera_front = camera 2: P2 offset 35 / 700 = 0.05 m along camera x from camera 0
    assert seq.info["kitti_cam0_from_camera_front"] == pytest.approx([-0.05, 0, 0])


def test_rings_from_point_order():
    az = np.concatenate([np.linspace(0, 2 * math.pi, 50, endpoint=False)] * 3)
    xyz = np.stack([np.cos(az), np.sin(az), np.zeros_like(az)], axis=1)
    r = kitti.rings_from_order(xyz)
    assert list(np.bincount(r)) == [50, 50, 50]


def expect_error(root, fragment):
    with pytest.raises(InputError) as e:
        kitti.read_sequence(root)
    assert fragment in str(e.value)
    return str(e.value)


def test_missing_calib(tmp_path):
    msg = expect_error(make_seq(str(tmp_path), calib=None), "calibration file missing")
    assert "calib/0000.txt" in msg


def test_truncated_bin(tmp_path):
    msg = expect_error(make_seq(str(tmp_path), sizes={1: 70}), "truncated sweep")
    assert "000001.bin" in msg


def test_label_wrong_columns(tmp_path):
    labels = LABEL % 0 + "1 7 Car 0 0 0 100 100 200 200 1.5 1.8 4.0 2.0 1.0\n"
    msg = expect_error(make_seq(str(tmp_path), labels=labels), "label line has 15 columns")
    assert "label_02/0000.txt:2" in msg


def test_frame_gap(tmp_path):
    root = make_seq(str(tmp_path), n=4)
    os.remove(os.path.join(root, "velodyne/0000/000002.bin"))
    assert "000003.bin" in expect_error(root, "frame gap")


def test_pose_line(tmp_path):
    msg = expect_error(make_seq(str(tmp_path), poses=IDENT + "1 0 0\n" + IDENT), "pose line has 3 values")
    assert "poses/0000.txt:2" in msg


def test_converter_exit_code_and_no_partial_bag(tmp_path):
    root = make_seq(str(tmp_path / "k"), sizes={2: 10})
    out = str(tmp_path / "out.bag")
    p = subprocess.run([sys.executable, os.path.join(SCRIPTS, "kitti_to_bag.py"), root, "--out", out],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert "000002.bin" in p.stderr and "truncated" in p.stderr
    assert not os.path.exists(out) and not os.path.exists(out + ".partial")
