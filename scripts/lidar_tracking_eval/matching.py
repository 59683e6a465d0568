"""BEV similarity between boxes: centre distance and rotated-rectangle IoU (no ROS)."""
import math

import numpy as np
from scipy.optimize import linear_sum_assignment


def corners(o):
    c, s = math.cos(o["yaw"]), math.sin(o["yaw"])
    hl, hw = o["l"] / 2.0, o["w"] / 2.0
    return [(o["x"] + c * dx - s * dy, o["y"] + s * dx + c * dy)
            for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]


def _area(poly):
    a = 0.0
    for (x1, y1), (x2, y2) in zip(poly, poly[1:] + poly[:1]):
        a += x1 * y2 - x2 * y1
    return abs(a) / 2.0


def _clip(subject, a, b):
    """Keeps the part of polygon `subject` left of the directed edge a->b (CCW clip)."""
    def inside(p):
        return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0

    def cross(p, q):
        x1, y1, x2, y2 = p[0], p[1], q[0], q[1]
        x3, y3, x4, y4 = a[0], a[1], b[0], b[1]
        den = (x1 - x2) * (y3 - y4) - (y1 - y2) * (x3 - x4)
        if abs(den) < 1e-12:
            return q
        t = ((x1 - x3) * (y3 - y4) - (y1 - y3) * (x3 - x4)) / den
        return (x1 + t * (x2 - x1), y1 + t * (y2 - y1))
    out = []
    for i, cur in enumerate(subject):
        prev = subject[i - 1]
        if inside(cur):
            if not inside(prev):
                out.append(cross(prev, cur))
            out.append(cur)
        elif inside(prev):
            out.append(cross(prev, cur))
    return out


def bev_iou(a, b):
    pa, pb = corners(a), corners(b)  # both counter-clockwise
    inter = pa
    for i in range(4):
        if not inter:
            break
        inter = _clip(inter, pb[i], pb[(i + 1) % 4])
    ia = _area(inter) if len(inter) >= 3 else 0.0
    union = a["l"] * a["w"] + b["l"] * b["w"] - ia
    return ia / union if union > 0 else 0.0


def distance_matrix(gts, trks):
    if not gts or not trks:
        return np.zeros((len(gts), len(trks)))
    g = np.array([[o["x"], o["y"]] for o in gts])
    t = np.array([[o["x"], o["y"]] for o in trks])
    return np.linalg.norm(g[:, None, :] - t[None, :, :], axis=2)


class Matcher:
    """Similarity for MOT: mode 'distance' (BEV centre, threshold in m) or 'iou' (BEV IoU).

    cost(): motmetrics distances, NaN where not matchable (distance in m, or 1 - IoU).
    similarity(): TrackEval scores in [0, 1]: IoU, or max(0, 1 - d / threshold) for distance
    (so HOTA's alpha = 0.5 means within half the threshold)."""

    def __init__(self, mode="distance", threshold=2.0):
        if mode not in ("distance", "iou"):
            raise ValueError("match mode must be distance or iou")
        self.mode, self.threshold = mode, threshold

    def similarity(self, gts, trks):
        if self.mode == "distance":
            d = distance_matrix(gts, trks)
            return np.clip(1.0 - d / self.threshold, 0.0, 1.0)
        return np.array([[bev_iou(g, t) for t in trks] for g in gts]).reshape(len(gts), len(trks))

    def cost(self, gts, trks):
        if self.mode == "distance":
            d = distance_matrix(gts, trks)
            d[d > self.threshold] = np.nan
            return d
        s = self.similarity(gts, trks)
        c = 1.0 - s
        c[s < self.threshold] = np.nan
        return c

    def matchable(self, gts, trks):
        """Boolean matrix of pairs within the threshold."""
        return ~np.isnan(self.cost(gts, trks)) if gts and trks else np.zeros((len(gts), len(trks)), bool)


def assign(cost):
    """Hungarian assignment on a cost matrix with NaN = forbidden -> list of (i, j)."""
    if cost.size == 0:
        return []
    big = 1e9
    c = np.where(np.isnan(cost), big, cost)
    rows, cols = linear_sum_assignment(c)
    return [(i, j) for i, j in zip(rows, cols) if c[i, j] < big]
