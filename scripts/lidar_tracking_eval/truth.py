"""Ground-truth boxes in the fixed frame and their states by finite differences (no ROS)."""
import math

import numpy as np

from .geometry import points_in_box, wrap_angle, yaw_of


def boxes_in_odom(seq):
    """-> list per frame of dicts: id, label, x, y, z, yaw, l, w, h (odom frame)."""
    out = []
    for fr in seq.frames:
        T = fr.T_odom_base @ seq.T_base_lidar
        yaw0 = yaw_of(T[:3, :3])
        objs = []
        for b in fr.boxes:
            p = T @ np.array([b.x, b.y, b.z, 1.0])
            objs.append({"id": b.track_id, "label": b.label, "x": float(p[0]), "y": float(p[1]),
                         "z": float(p[2]), "yaw": wrap_angle(b.yaw + yaw0), "l": b.length, "w": b.width,
                         "h": b.height})
        out.append(objs)
    return out


def finite_difference_states(frames_objs, stamps):
    """Adds vx, vy, yaw_rate (and 'state_valid') to every object from its own track's labelled
    positions: central differences where the track has both neighbour frames, one-sided at its
    ends, invalid for a track seen in one frame only."""
    tracks = {}
    for k, objs in enumerate(frames_objs):
        for o in objs:
            tracks.setdefault(o["id"], {})[k] = o
    for tid, by_k in tracks.items():
        for k, o in by_k.items():
            prev, nxt = by_k.get(k - 1), by_k.get(k + 1)
            a, b = (prev or o), (nxt or o)
            ka, kb = (k - 1 if prev else k), (k + 1 if nxt else k)
            if ka == kb:
                o.update(vx=0.0, vy=0.0, yaw_rate=0.0, state_valid=False)
                continue
            dt = stamps[kb] - stamps[ka]
            o.update(vx=(b["x"] - a["x"]) / dt, vy=(b["y"] - a["y"]) / dt,
                     yaw_rate=wrap_angle(b["yaw"] - a["yaw"]) / dt, state_valid=True)
    return frames_objs


def count_and_label_points(pts, boxes, object_base=1000):
    """Number of points in each box (lidar frame), and label the points inside a box with
    object_base + track id where they carry no label yet."""
    xyz = np.stack([pts["x"], pts["y"], pts["z"]], axis=1)
    hits = []
    for b in boxes:
        m = points_in_box(xyz, b.x, b.y, b.z, b.yaw, b.length, b.width, b.height)
        hits.append(int(m.sum()))
        free = m & (pts["label"] == 0)
        pts["label"][free] = object_base + b.track_id
    return hits
