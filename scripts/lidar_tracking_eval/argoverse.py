"""Reader of one Argoverse 1 tracking log folder into a Sequence.

Layout: lidar/PC_<ns>.ply (egovehicle frame), poses/city_SE3_egovehicle_<ns>.json (rotation
w x y z, translation; egovehicle -> city), per_sweep_annotations_amodal/
tracked_object_labels_<ns>.json (egovehicle frame), vehicle_calibration_info.json (up/down
lidar and camera extrinsics, w x y z quaternions). The `lidar` frame written is the roof ("up")
lidar; base_link is the egovehicle frame; odom is the egovehicle frame of the first sweep.
"""
import json
import os
import re
import zlib

import numpy as np

from .errors import InputError
from .geometry import inv_tf, make_tf, quat_to_rot, wrap_angle, yaw_of
from .sequence import (CLASS_BUS, CLASS_CAR, CLASS_CYCLIST, CLASS_PEDESTRIAN, CLASS_TRUCK,
                       CLASS_UNKNOWN, POINT_DTYPE, Box, CameraInfo, Frame, Sequence)

ARGOVERSE_CLASSES = {"VEHICLE": CLASS_CAR, "EMERGENCY_VEHICLE": CLASS_CAR, "LARGE_VEHICLE": CLASS_TRUCK,
                     "TRAILER": CLASS_TRUCK, "BUS": CLASS_BUS, "SCHOOL_BUS": CLASS_BUS,
                     "BICYCLIST": CLASS_CYCLIST, "MOTORCYCLIST": CLASS_CYCLIST,
                     "PEDESTRIAN": CLASS_PEDESTRIAN}
PLY_TYPES = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8", "uchar": "u1",
             "uint8": "u1", "char": "i1", "int8": "i1", "ushort": "<u2", "uint16": "<u2", "short": "<i2",
             "int16": "<i2", "uint": "<u4", "uint32": "<u4", "int": "<i4", "int32": "<i4"}
CAMERA_KEY = "image_raw_ring_front_center"


def uuid_to_id(uuid):
    """Stable uint32 track id from a track UUID (CRC32; never 0)."""
    return zlib.crc32(uuid.encode("utf-8")) or 1


def read_ply(path):
    """Binary little-endian PLY with one vertex element -> structured array."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply") or end < 0:
        raise InputError(path, "not a PLY file (no 'ply' magic or end_header)")
    header = data[:end].decode("ascii", "replace").splitlines()
    fmt, count, fields = None, None, []
    for n, line in enumerate(header, 1):
        tok = line.split()
        if not tok:
            continue
        if tok[0] == "format":
            fmt = tok[1]
        elif tok[0] == "element":
            if tok[1] != "vertex":
                raise InputError(path, "unsupported PLY element '%s'" % tok[1], n)
            count = int(tok[2])
        elif tok[0] == "property":
            if tok[1] not in PLY_TYPES:
                raise InputError(path, "unsupported PLY property type '%s'" % tok[1], n)
            fields.append((tok[2], PLY_TYPES[tok[1]]))
    if fmt != "binary_little_endian" or count is None:
        raise InputError(path, "only binary_little_endian PLY with a vertex element is supported")
    dt = np.dtype(fields)
    body = data[end + len(b"end_header\n"):]
    if len(body) < count * dt.itemsize:
        raise InputError(path, "truncated PLY: %d bytes for %d vertices of %d bytes" % (len(body), count, dt.itemsize))
    arr = np.frombuffer(body, dtype=dt, count=count)
    for name in ("x", "y", "z"):
        if name not in arr.dtype.names:
            raise InputError(path, "PLY lacks field '%s'" % name)
    return arr


def read_json(path):
    if not os.path.isfile(path):
        raise InputError(path, "file missing")
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(path, "invalid JSON: %s" % e.msg, e.lineno)


def se3_from_json(d, path, quat_key="rotation"):
    """{rotation: [w,x,y,z] or {coefficients: [w,x,y,z]}, translation: [x,y,z]} -> 4x4."""
    try:
        q = d[quat_key]
        if isinstance(q, dict):
            q = q["coefficients"]
        w, x, y, z = [float(v) for v in q]
        t = [float(v) for v in d["translation"]]
    except (KeyError, TypeError, ValueError):
        raise InputError(path, "expected rotation (w x y z) and translation")
    return make_tf(quat_to_rot(x, y, z, w), t)


def _stamps(folder, pattern):
    if not os.path.isdir(folder):
        raise InputError(folder, "folder missing")
    out = {}
    for f in os.listdir(folder):
        m = re.fullmatch(pattern, f)
        if m:
            out[int(m.group(1))] = os.path.join(folder, f)
    return out


def read_log(log_dir, start_stamp=1000.0):
    log_dir = os.path.abspath(log_dir)
    calib_path = os.path.join(log_dir, "vehicle_calibration_info.json")
    calib = read_json(calib_path)
    if "vehicle_SE3_up_lidar_" not in calib:
        raise InputError(calib_path, "calibration lacks vehicle_SE3_up_lidar_")
    T_base_lidar = se3_from_json(calib["vehicle_SE3_up_lidar_"], calib_path)
    T_lidar_base = inv_tf(T_base_lidar)
    T_base_camera, camera = None, None
    for cam in calib.get("camera_data_", []):
        if cam.get("key") == CAMERA_KEY:
            v = cam["value"]
            T_base_camera = se3_from_json(v["vehicle_SE3_camera_"], calib_path)
            fx, fy, cx, cy = (v["focal_length_x_px_"], v["focal_length_y_px_"], v["focal_center_x_px_"],
                              v["focal_center_y_px_"])
            camera = CameraInfo(width=1920, height=1200, K=[fx, 0, cx, 0, fy, cy, 0, 0, 1],
                                P=[fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0], R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                                D=[0.0] * 5)

    sweeps = _stamps(os.path.join(log_dir, "lidar"), r"PC_(\d+)\.ply")
    poses = _stamps(os.path.join(log_dir, "poses"), r"city_SE3_egovehicle_(\d+)\.json")
    ann_dir = os.path.join(log_dir, "per_sweep_annotations_amodal")
    anns = _stamps(ann_dir, r"tracked_object_labels_(\d+)\.json") if os.path.isdir(ann_dir) else {}
    if not sweeps:
        raise InputError(os.path.join(log_dir, "lidar"), "no PC_<stamp>.ply sweeps")
    stamps = sorted(sweeps)
    for ts in stamps:
        if ts not in poses:
            raise InputError(os.path.join(log_dir, "poses", "city_SE3_egovehicle_%d.json" % ts),
                             "pose missing for sweep PC_%d.ply" % ts)
    T_city_ego = {ts: se3_from_json(read_json(poses[ts]), poses[ts]) for ts in stamps}
    T_odom_city = inv_tf(T_city_ego[stamps[0]])

    frames = []
    for k, ts in enumerate(stamps):
        boxes = []
        if ts in anns:
            labels = read_json(anns[ts])
            if not isinstance(labels, list):
                raise InputError(anns[ts], "expected a list of labelled objects")
            for j, o in enumerate(labels):
                try:
                    c = o["center"]
                    r = o["rotation"]
                    R = quat_to_rot(float(r["x"]), float(r["y"]), float(r["z"]), float(r["w"]))
                    p = T_lidar_base @ np.array([float(c["x"]), float(c["y"]), float(c["z"]), 1.0])
                    yaw = yaw_of(T_lidar_base[:3, :3] @ R)
                    boxes.append(Box(uuid_to_id(o["track_label_uuid"]),
                                     ARGOVERSE_CLASSES.get(o["label_class"], CLASS_UNKNOWN),
                                     float(p[0]), float(p[1]), float(p[2]), wrap_angle(yaw),
                                     float(o["length"]), float(o["width"]), float(o["height"])))
                except (KeyError, TypeError, ValueError):
                    raise InputError(anns[ts], "object %d lacks center/rotation/size/track_label_uuid" % j)

        def load(path=sweeps[ts]):
            ply = read_ply(path)
            xyz = np.stack([ply["x"], ply["y"], ply["z"], np.ones(len(ply))], axis=1).astype(np.float64)
            q = xyz @ T_lidar_base.T
            pts = np.zeros(len(ply), POINT_DTYPE)
            pts["x"], pts["y"], pts["z"] = q[:, 0], q[:, 1], q[:, 2]
            if "intensity" in ply.dtype.names:
                pts["intensity"] = ply["intensity"]
            if "laser_number" in ply.dtype.names:
                pts["ring"] = ply["laser_number"].astype(np.uint16)
            else:
                pts["ring"] = 0xFFFF
            return pts
        frames.append(Frame(index=k, stamp=start_stamp + (ts - stamps[0]) * 1e-9,
                            T_odom_base=T_odom_city @ T_city_ego[ts], load_points=load, boxes=boxes))
    name = os.path.basename(log_dir.rstrip("/"))
    info = {"dataset": "argoverse1", "sequence": name, "root": log_dir, "state_truth": "finite_difference",
            "fov_camera": None}
    return Sequence(name="argoverse_%s" % name, dataset="argoverse1", T_base_lidar=T_base_lidar, frames=frames,
                    T_base_camera=T_base_camera, camera=camera, info=info)
