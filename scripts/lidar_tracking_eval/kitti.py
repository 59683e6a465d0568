"""Reader of the KITTI tracking layout (velodyne/SSSS/*.bin, label_02/SSSS.txt, calib/SSSS.txt,
poses/SSSS.txt or oxts/SSSS.txt) into a Sequence.

Frames: KITTI labels and poses live in the rectified camera-0 frame (x right, y down, z
forward). T_cam_velo = R_rect * Tr_velo_cam maps Velodyne points into it. The tf tree written is
odom -> base_link (per sweep) -> lidar (static, z = sensor height), base_link -> camera_front
(static, the rectified camera 2 with the P2 offset). base_link is the ground under the lidar with
the lidar's axes; odom is base_link at frame 0.
"""
import math
import os

import numpy as np

from .errors import InputError
from .geometry import inv_tf, make_tf, wrap_angle
from .sequence import (CLASS_BUS, CLASS_CAR, CLASS_CYCLIST, CLASS_DONT_CARE, CLASS_PEDESTRIAN,
                       CLASS_TRUCK, CLASS_UNKNOWN, POINT_DTYPE, Box, CameraInfo, Frame, Sequence)

KITTI_CLASSES = {"Car": CLASS_CAR, "Van": CLASS_CAR, "Truck": CLASS_TRUCK, "Tram": CLASS_BUS,
                 "Cyclist": CLASS_CYCLIST, "Pedestrian": CLASS_PEDESTRIAN,
                 "Person_sitting": CLASS_PEDESTRIAN, "Misc": CLASS_UNKNOWN,
                 "DontCare": CLASS_DONT_CARE}
LABEL_COLUMNS = 17          # frame track_id type truncated occluded alpha bbox(4) dims(3) loc(3) ry
LABEL_COLUMNS_SCORED = 18   # tracking results carry a trailing score
DEFAULT_SENSOR_HEIGHT = 1.73
DEFAULT_IMAGE_SIZE = (1242, 375)  # 2011_09_26 drives
FRAME_PERIOD = 0.1

CALIB_ALIASES = {"R0_rect": "R_rect", "Tr_velo_to_cam": "Tr_velo_cam", "Tr_imu_to_velo": "Tr_imu_velo"}
CALIB_SIZES = {"P0": 12, "P1": 12, "P2": 12, "P3": 12, "R_rect": 9, "Tr_velo_cam": 12,
               "Tr_imu_velo": 12}


def read_calib(path):
    """calib/SSSS.txt -> dict of numpy arrays (P2 3x4, R_rect 3x3, Tr_velo_cam 3x4, ...)."""
    if not os.path.isfile(path):
        raise InputError(path, "calibration file missing")
    out = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if not tok:
                continue
            key = tok[0].rstrip(":")
            key = CALIB_ALIASES.get(key, key)
            try:
                vals = [float(v) for v in tok[1:]]
            except ValueError:
                raise InputError(path, "non-numeric value in '%s'" % key, n)
            if key in CALIB_SIZES and len(vals) != CALIB_SIZES[key]:
                raise InputError(path, "%s has %d values, expected %d" % (key, len(vals), CALIB_SIZES[key]), n)
            out[key] = np.array(vals)
    for key in ("P2", "R_rect", "Tr_velo_cam"):
        if key not in out:
            raise InputError(path, "calibration lacks %s" % key)
    return {"P2": out["P2"].reshape(3, 4), "R_rect": out["R_rect"].reshape(3, 3),
            "Tr_velo_cam": out["Tr_velo_cam"].reshape(3, 4),
            "Tr_imu_velo": out["Tr_imu_velo"].reshape(3, 4) if "Tr_imu_velo" in out else None}


def cam_from_velo(calib):
    """4x4 T_cam_velo: Velodyne -> rectified camera 0."""
    R = make_tf(calib["R_rect"])
    Tv = np.vstack([calib["Tr_velo_cam"], [0, 0, 0, 1]])
    return R @ Tv


def read_poses(path):
    """poses/SSSS.txt: one 3x4 row-major camera-0 pose per line -> list of 4x4."""
    poses = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if not tok:
                continue
            if len(tok) != 12:
                raise InputError(path, "pose line has %d values, expected 12" % len(tok), n)
            try:
                poses.append(np.vstack([np.array([float(v) for v in tok]).reshape(3, 4), [0, 0, 0, 1]]))
            except ValueError:
                raise InputError(path, "non-numeric pose value", n)
    return poses


def read_oxts(path):
    """oxts/SSSS.txt (lat lon alt roll pitch yaw ... , 30 values) -> list of 4x4 T_world_imu,
    with the KITTI devkit's Mercator projection scaled at the first latitude."""
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if not tok:
                continue
            if len(tok) != 30:
                raise InputError(path, "oxts line has %d values, expected 30" % len(tok), n)
            try:
                rows.append([float(v) for v in tok[:6]])
            except ValueError:
                raise InputError(path, "non-numeric oxts value", n)
    poses = []
    earth = 6378137.0
    scale = None
    for lat, lon, alt, roll, pitch, yaw in rows:
        if scale is None:
            scale = math.cos(math.radians(lat))
        tx = scale * math.radians(lon) * earth
        ty = scale * earth * math.log(math.tan(math.radians(90 + lat) / 2))
        cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                                  math.cos(yaw), math.sin(yaw))
        Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        poses.append(make_tf(Rz @ Ry @ Rx, [tx, ty, alt]))
    return poses


def read_labels(path):
    """label_02/SSSS.txt -> {frame: [row dict]}; every line must have 17 (or 18) columns."""
    frames = {}
    if not os.path.isfile(path):
        raise InputError(path, "label file missing")
    with open(path) as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if not tok:
                continue
            if len(tok) not in (LABEL_COLUMNS, LABEL_COLUMNS_SCORED):
                raise InputError(path, "label line has %d columns, expected %d" % (len(tok), LABEL_COLUMNS), n)
            if tok[2] not in KITTI_CLASSES:
                raise InputError(path, "unknown object type '%s'" % tok[2], n)
            try:
                v = [float(x) for x in tok[3:]]
                row = {"frame": int(tok[0]), "track_id": int(tok[1]), "type": tok[2],
                       "bbox": tuple(v[3:7]), "h": v[7], "w": v[8], "l": v[9],
                       "loc": (v[10], v[11], v[12]), "ry": v[13], "line": n}
            except ValueError:
                raise InputError(path, "non-numeric value in label line", n)
            if row["frame"] < 0:
                raise InputError(path, "negative frame number", n)
            frames.setdefault(row["frame"], []).append(row)
    return frames


def label_to_box(row, T_velo_cam):
    """One labelled camera-frame box -> Box in the Velodyne frame (centre, yaw about z)."""
    x, y, z = row["loc"]
    centre_cam = np.array([x, y - row["h"] / 2.0, z, 1.0])
    c = T_velo_cam @ centre_cam
    # Heading: the camera-frame direction (cos ry, 0, -sin ry) rotated into the Velodyne frame.
    d = T_velo_cam[:3, :3] @ np.array([math.cos(row["ry"]), 0.0, -math.sin(row["ry"])])
    yaw = math.atan2(d[1], d[0])
    return Box(row["track_id"], KITTI_CLASSES[row["type"]], float(c[0]), float(c[1]), float(c[2]),
               wrap_angle(yaw), row["l"], row["w"], row["h"])


def read_bin(path):
    """velodyne .bin -> (N, 4) float32; size must be a multiple of 16 bytes."""
    size = os.path.getsize(path)
    if size % 16 != 0:
        raise InputError(path, "truncated sweep: %d bytes is not a multiple of 16 (x y z r float32)" % size)
    return np.fromfile(path, dtype="<f4").reshape(-1, 4)


def rings_from_order(xyz):
    """Ring index per point from the Velodyne point order. The bins list the lasers one after
    another, each sweeping azimuth through one full turn (in KITTI from the front,
    counter-clockwise). The -pi/+pi wrap happens inside a ring; a new ring starts where the
    unwrapped azimuth has completed a further full turn since the first point."""
    n = len(xyz)
    if n == 0:
        return np.zeros(0, np.uint16)
    u = np.unwrap(np.arctan2(xyz[:, 1], xyz[:, 0]).astype(np.float64))
    direction = 1.0 if u[-1] >= u[0] else -1.0
    s = np.maximum.accumulate(direction * (u - u[0]))
    ring = np.floor(s / (2 * math.pi)).astype(np.int64)
    return np.clip(ring, 0, 65534).astype(np.uint16)


def make_points(raw):
    pts = np.zeros(len(raw), POINT_DTYPE)
    pts["x"], pts["y"], pts["z"], pts["intensity"] = raw[:, 0], raw[:, 1], raw[:, 2], raw[:, 3]
    pts["ring"] = rings_from_order(raw[:, :3])
    return pts


def read_sequence(root, seq="0000", sensor_height=DEFAULT_SENSOR_HEIGHT, start_stamp=1000.0,
                  image_size=DEFAULT_IMAGE_SIZE, max_frames=None):
    """Validate a whole KITTI tracking sequence and return it as a Sequence (clouds lazily)."""
    root = os.path.abspath(root)
    vel_dir = os.path.join(root, "velodyne", seq)
    if not os.path.isdir(vel_dir):
        raise InputError(vel_dir, "velodyne folder missing")
    calib_path = os.path.join(root, "calib", seq + ".txt")
    calib = read_calib(calib_path)
    labels = read_labels(os.path.join(root, "label_02", seq + ".txt"))

    bins = sorted(f for f in os.listdir(vel_dir) if f.endswith(".bin"))
    if not bins:
        raise InputError(vel_dir, "no .bin sweeps")
    indices = []
    for b in bins:
        try:
            indices.append(int(b[:-4]))
        except ValueError:
            raise InputError(os.path.join(vel_dir, b), "sweep file name is not a frame number")
    for prev, cur, name in zip(indices, indices[1:], bins[1:]):
        if cur != prev + 1:
            raise InputError(os.path.join(vel_dir, name), "frame gap: frame %06d follows %06d" % (cur, prev))
    if indices[0] != 0:
        raise InputError(os.path.join(vel_dir, bins[0]), "sequence does not start at frame 000000")
    for b in bins:
        p = os.path.join(vel_dir, b)
        if os.path.getsize(p) % 16 != 0:
            read_bin(p)  # raises with the message
    if max_frames:
        indices = indices[:max_frames]
        bins = bins[:max_frames]
    last = indices[-1]
    label_path = os.path.join(root, "label_02", seq + ".txt")
    for fr, rows in labels.items():
        if fr > last and not max_frames:
            raise InputError(label_path, "label for frame %d but the last sweep is %06d" % (fr, last), rows[0]["line"])

    T_cam_velo = cam_from_velo(calib)
    T_velo_cam = inv_tf(T_cam_velo)
    pose_path = os.path.join(root, "poses", seq + ".txt")
    oxts_path = os.path.join(root, "oxts", seq + ".txt")
    if os.path.isfile(pose_path):
        cam_poses = read_poses(pose_path)
        if len(cam_poses) < len(indices):
            raise InputError(pose_path, "%d poses for %d sweeps" % (len(cam_poses), len(indices)))
        T_w0_velo = cam_poses[0] @ T_cam_velo
        velo_poses = [inv_tf(T_w0_velo) @ P @ T_cam_velo for P in cam_poses]
        pose_source = "poses"
    elif os.path.isfile(oxts_path):
        if calib["Tr_imu_velo"] is None:
            raise InputError(calib_path, "calibration lacks Tr_imu_velo, needed with oxts poses")
        imu_poses = read_oxts(oxts_path)
        if len(imu_poses) < len(indices):
            raise InputError(oxts_path, "%d oxts rows for %d sweeps" % (len(imu_poses), len(indices)))
        T_velo_imu = np.vstack([calib["Tr_imu_velo"], [0, 0, 0, 1]])
        T_imu_velo = inv_tf(T_velo_imu)
        T_w0_velo = imu_poses[0] @ T_imu_velo
        velo_poses = [inv_tf(T_w0_velo) @ P @ T_imu_velo for P in imu_poses]
        pose_source = "oxts"
    else:
        raise InputError(pose_path, "no ego poses: neither poses/%s.txt nor oxts/%s.txt" % (seq, seq))

    T_base_lidar = make_tf(t=[0.0, 0.0, sensor_height])
    T_lidar_base = inv_tf(T_base_lidar)
    # Camera 2 (left colour): P2 = K [I | t] in rectified camera-0 coordinates, t = P2[:,3] / f.
    P2 = calib["P2"]
    K = P2[:, :3]
    t2 = np.linalg.solve(K, P2[:, 3])
    T_cam2_cam0 = make_tf(t=t2)
    T_base_camera = T_base_lidar @ T_velo_cam @ inv_tf(T_cam2_cam0)
    camera = CameraInfo(width=image_size[0], height=image_size[1],
                        K=[float(v) for v in K.reshape(-1)],
                        P=[float(K[0, 0]), 0.0, float(K[0, 2]), 0.0, 0.0, float(K[1, 1]), float(K[1, 2]), 0.0,
                           0.0, 0.0, 1.0, 0.0],
                        R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], D=[0.0] * 5)

    frames = []
    for k, (idx, b) in enumerate(zip(indices, bins)):
        path = os.path.join(vel_dir, b)
        boxes, dont_care = [], []
        for row in labels.get(idx, []):
            if row["type"] == "DontCare":
                dont_care.append(tuple(row["bbox"]))
            else:
                boxes.append(label_to_box(row, T_velo_cam))
        frames.append(Frame(index=idx, stamp=start_stamp + FRAME_PERIOD * idx,
                            T_odom_base=T_base_lidar @ velo_poses[k] @ T_lidar_base,
                            load_points=(lambda p=path: make_points(read_bin(p))),
                            boxes=boxes, dont_care=dont_care))
    info = {"dataset": "kitti", "sequence": seq, "root": root, "state_truth": "finite_difference",
            "pose_source": pose_source, "fov_camera": "camera_front", "dont_care_topic": "/ground_truth/dont_care",
            "sensor_height": sensor_height, "first_frame": indices[0],
            "kitti_cam0_from_camera_front": [float(-v) for v in t2]}
    return Sequence(name="kitti_%s" % seq, dataset="kitti", T_base_lidar=T_base_lidar, frames=frames,
                    T_base_camera=T_base_camera, camera=camera, info=info)
