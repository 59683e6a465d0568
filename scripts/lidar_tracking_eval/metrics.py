"""Scoring of one run: CLEAR MOT (py-motmetrics), HOTA (TrackEval), detection, state, ground.

Input objects are dicts in the fixed frame (x, y, yaw, l, w, id, label, ...). GT objects carry
`care` (inside the evaluated region: range, field of view, at least min_points lidar returns);
tracks and detections carry `in_region` and `dont_care` (centre inside a KITTI DontCare box).
Tracks and detections outside the region are not scored; those that match no cared-for GT but
fall on an ignored GT or a DontCare region are dropped instead of counted as false positives.
"""
import contextlib
import io
import math

import numpy as np

from .geometry import wrap_angle
from .matching import Matcher, assign

GROUPS = {"vehicle": (1, 2, 3), "pedestrian": (5,), "cyclist": (4,)}
TRACK_STATE_TENTATIVE, TRACK_STATE_CONFIRMED, TRACK_STATE_COASTING = 0, 1, 2


def _import_libs():
    with contextlib.redirect_stdout(io.StringIO()):  # trackeval prints a pycocotools note
        import motmetrics
        import trackeval
    return motmetrics, trackeval


def filter_frame(gts, hyps, matcher, group=None):
    """-> (cared GT, kept hypotheses) of one frame for one class group (None: all classes)."""
    in_group = (lambda o: True) if group is None else (lambda o: o["label"] in group)
    care = [g for g in gts if g["care"] and in_group(g)]
    ignore = [g for g in gts if not g["care"] and in_group(g)]
    hyps = [h for h in hyps if h["in_region"] and in_group(h)]
    matched = {j for _, j in assign(matcher.cost(care, hyps))}
    near_ignored = matcher.matchable(ignore, hyps).any(axis=0) if ignore and hyps else np.zeros(len(hyps), bool)
    kept = [h for j, h in enumerate(hyps) if j in matched or not (near_ignored[j] or h.get("dont_care", False))]
    return care, kept


def mot_metrics(frames_gt, frames_trk, matcher, group=None):
    """CLEAR MOT + HOTA of one class group over a sequence. None when the group has no GT."""
    mm, trackeval = _import_libs()
    acc = mm.MOTAccumulator(auto_id=False)
    gt_map, trk_map = {}, {}
    hota_data = {"gt_ids": [], "tracker_ids": [], "similarity_scores": []}
    n_gt = n_trk = 0
    for k, (gts, trks) in enumerate(zip(frames_gt, frames_trk)):
        care, kept = filter_frame(gts, trks or [], matcher, group)
        acc.update([g["id"] for g in care], [t["id"] for t in kept], matcher.cost(care, kept), frameid=k)
        gi = np.array([gt_map.setdefault(g["id"], len(gt_map)) for g in care], dtype=int)
        ti = np.array([trk_map.setdefault(t["id"], len(trk_map)) for t in kept], dtype=int)
        hota_data["gt_ids"].append(gi)
        hota_data["tracker_ids"].append(ti)
        hota_data["similarity_scores"].append(matcher.similarity(care, kept).reshape(len(care), len(kept)))
        n_gt += len(care)
        n_trk += len(kept)
    if n_gt == 0:
        return None
    names = ["mota", "motp", "num_switches", "num_fragmentations", "mostly_tracked", "mostly_lost",
             "num_unique_objects", "num_false_positives", "num_misses", "num_objects", "precision", "recall"]
    s = mm.metrics.create().compute(acc, metrics=names, name="seq").iloc[0]
    motp = float(s["motp"]) if not math.isnan(s["motp"]) else None
    if motp is not None and matcher.mode == "iou":
        motp = 1.0 - motp  # mean BEV IoU of the matches
    hota_data.update(num_timesteps=len(frames_gt), num_gt_ids=len(gt_map), num_tracker_ids=len(trk_map),
                     num_gt_dets=n_gt, num_tracker_dets=n_trk)
    with contextlib.redirect_stdout(io.StringIO()):
        h = trackeval.metrics.HOTA().eval_sequence(hota_data)
    return {"MOTA": float(s["mota"]), "MOTP": motp, "HOTA": float(np.mean(h["HOTA"])),
            "DetA": float(np.mean(h["DetA"])), "AssA": float(np.mean(h["AssA"])),
            "IDS": int(s["num_switches"]), "FRAG": int(s["num_fragmentations"]),
            "MT": int(s["mostly_tracked"]), "ML": int(s["mostly_lost"]), "GT_IDS": int(s["num_unique_objects"]),
            "FP": int(s["num_false_positives"]), "FN": int(s["num_misses"]), "GT": int(s["num_objects"])}


def heading_error_mod_pi(a, b):
    """Unsigned heading difference ignoring the 180 deg ambiguity, in [0, pi/2]."""
    return abs(wrap_angle(2.0 * (a - b))) / 2.0


def detection_metrics(frames_gt, frames_det, radius=1.0):
    """Recall / precision of detections within `radius` m of a labelled object, and the median
    heading error of the matched ones (mod 180 deg: a box's heading is ambiguous)."""
    m = Matcher("distance", radius)
    tp = n_gt = n_det = 0
    heading, samples = [], []
    for gts, dets in zip(frames_gt, frames_det):
        if dets is None:
            dets = []
        care, kept = filter_frame(gts, dets, m, None)
        pairs = assign(m.cost(care, kept))
        tp += len(pairs)
        n_gt += len(care)
        n_det += len(kept)
        for i, j in pairs:
            g, d = care[i], kept[j]
            heading.append(heading_error_mod_pi(g["yaw"], d["yaw"]))
            samples.append((g["range"], math.hypot(g["x"] - d["x"], g["y"] - d["y"])))
    return {"recall": tp / n_gt if n_gt else None, "precision": tp / n_det if n_det else None,
            "heading_err_deg_median": math.degrees(float(np.median(heading))) if heading else None,
            "tp": tp, "gt": n_gt, "detections": n_det}, samples


def state_metrics(frames_gt, frames_trk, matcher):
    """State errors of confirmed tracks matched (per frame) to cared-for GT with a known state.
    Also, for vehicles only (the tracker issue's targets): speed and yaw-rate RMSE, heading error of moving vehicles (GT speed > 1 m/s, full circle: the direction must be
    resolved) and the speed reported for parked vehicles (GT speed < 0.1 m/s)."""
    speed, vel, yaw, yaw_rate, samples = [], [], [], [], []
    moving_yaw, parked_speed, veh_speed, veh_yaw_rate = [], [], [], []
    veh = GROUPS["vehicle"]
    for gts, trks in zip(frames_gt, frames_trk):
        care = [g for g in gts if g["care"] and g.get("state_valid", True)]
        conf = [t for t in (trks or []) if t["in_region"] and t.get("state") == TRACK_STATE_CONFIRMED]
        for i, j in assign(matcher.cost(care, conf)):
            g, t = care[i], conf[j]
            speed.append(math.hypot(t["vx"], t["vy"]) - math.hypot(g["vx"], g["vy"]))
            vel.append(math.hypot(t["vx"] - g["vx"], t["vy"] - g["vy"]))
            yaw.append(abs(wrap_angle(t["yaw"] - g["yaw"])))
            if t.get("has_yaw_rate") and g.get("has_yaw_rate", True):
                yaw_rate.append(t["yaw_rate"] - g["yaw_rate"])
            samples.append((g["range"], math.hypot(g["x"] - t["x"], g["y"] - t["y"]), vel[-1]))
            if g["label"] in veh:
                veh_speed.append(speed[-1])
                if t.get("has_yaw_rate") and g.get("has_yaw_rate", True):
                    veh_yaw_rate.append(yaw_rate[-1])
                gs = math.hypot(g["vx"], g["vy"])
                if gs > 1.0:
                    moving_yaw.append(yaw[-1])
                elif gs < 0.1:
                    parked_speed.append(math.hypot(t["vx"], t["vy"]))

    def rmse(v):
        return float(np.sqrt(np.mean(np.square(v)))) if v else None
    return {"speed_rmse": rmse(speed), "velocity_rmse": rmse(vel),
            "yaw_err_deg_median": math.degrees(float(np.median(yaw))) if yaw else None,
            "yaw_rate_rmse": rmse(yaw_rate), "samples": len(vel),
            "vehicle_speed_rmse": rmse(veh_speed), "vehicle_yaw_rate_rmse": rmse(veh_yaw_rate),
            "moving_vehicle_yaw_err_deg_median": math.degrees(float(np.median(moving_yaw))) if moving_yaw else None,
            "parked_vehicle_speed_median": float(np.median(parked_speed)) if parked_speed else None,
            "parked_vehicle_speed_p95": float(np.percentile(parked_speed, 95)) if parked_speed else None}, samples


def ground_metrics(counts):
    """counts: per sweep {'points_ground': (ground, other, unlabelled), 'points_nonground': ...}.
    Ground = label 1; other labelled points (static, objects) are non-ground; unlabelled skipped."""
    tp = fp = fn = 0
    for c in counts:
        g, ng = c.get("points_ground"), c.get("points_nonground")
        if g is None or ng is None:
            continue
        tp += g[0]
        fp += g[1]
        fn += ng[0]
    if tp + fn == 0:
        return {"precision": None, "recall": None, "f1": None}
    p = tp / (tp + fp) if tp + fp else None
    r = tp / (tp + fn)
    f1 = 2 * p * r / (p + r) if p and r else None
    return {"precision": p, "recall": r, "f1": f1}


def _in_footprint(gt, x, y, margin):
    c, s = math.cos(gt["yaw"]), math.sin(gt["yaw"])
    dx, dy = x - gt["x"], y - gt["y"]
    u, v = c * dx + s * dy, -s * dx + c * dy
    return abs(u) <= 0.5 * gt["l"] + margin and abs(v) <= 0.5 * gt["w"] + margin


def split_rates(frames_obj, frames_det, select, min_points=30, min_sweeps=10, margin=0.3):
    """Of the (object, sweep) pairs with select(object) and >= min_points lidar points, the
    fraction where two or more detections (any class) have their centre on the object's footprint
    (+ margin m); the worst single object's fraction (objects seen in >= min_sweeps sweeps); and
    the number of such objects."""
    split = total = 0
    per_object = {}
    for objs, dets in zip(frames_obj, frames_det):
        dets = dets or []
        for o in objs:
            if o["in_region"] and o["hits"] >= min_points and select(o):
                k = sum(1 for d in dets if _in_footprint(o, d["x"], d["y"], margin))
                total += 1
                split += k >= 2
                s = per_object.setdefault(o["id"], [0, 0])
                s[0] += k >= 2
                s[1] += 1
    seen = [s[0] / s[1] for s in per_object.values() if s[1] >= min_sweeps]
    return (split / total if total else None), (max(seen) if seen else None), len(seen), \
        sum(1 for f in seen if f > 0.05)


def detection_targets(frames_gt, frames_det, radius=2.0, frames_static=None):
    """The clustering issue's figures, each with its own GT selection (independent of --range and
    --min-points; the field-of-view flag of the run still applies):
    - vehicle recall within 40 m (GT vehicles with >= 1 lidar point; a detection of any class
      within `radius` m, one-to-one), and the same asking for a vehicle-class detection;
    - road-user recall for GT with >= 30 points within 50 m;
    - median heading error (mod 180 deg) of matched vehicles with >= 100 points;
    - split rate: of (parked vehicle, sweep) pairs with >= 30 points, the fraction where two or
      more detections have their centre on the vehicle's footprint (+0.3 m); and the worst
      single parked vehicle's fraction of sweeps split (vehicles seen in >= 10 sweeps);
    - the same for the static objects with ground truth (frames_static: simulated hedges), when
      there are any."""
    m = Matcher("distance", radius)
    veh = set(GROUPS["vehicle"])
    out = {}

    def recall(select, det_filter=lambda d: True):
        tp = n = 0
        for gts, dets in zip(frames_gt, frames_det):
            g = [o for o in gts if o["in_region"] and not o.get("dont_care") and o["label"] != 255 and select(o)]
            d = [o for o in (dets or []) if det_filter(o)]
            tp += len(assign(m.cost(g, d)))
            n += len(g)
        return (tp / n if n else None), n
    out["vehicle_recall_40m"], out["vehicle_gt_40m"] = recall(lambda o: o["label"] in veh and o["range"] <= 40 and o["hits"] >= 1)
    out["vehicle_recall_40m_as_vehicle"], _ = recall(lambda o: o["label"] in veh and o["range"] <= 40 and o["hits"] >= 1,
                                                     lambda d: d["label"] in veh)
    out["road_user_recall_30pts"], out["road_user_gt_30pts"] = recall(lambda o: o["label"] in (1, 2, 3, 4, 5) and o["range"] <= 50 and o["hits"] >= 30)
    heading = []
    for gts, dets in zip(frames_gt, frames_det):
        dets = dets or []
        g = [o for o in gts if o["in_region"] and o["label"] in veh and o["hits"] >= 100]
        for i, j in assign(m.cost(g, dets)):
            heading.append(heading_error_mod_pi(g[i]["yaw"], dets[j]["yaw"]))
    out["vehicle_heading_err_deg_median_100pts"] = math.degrees(float(np.median(heading))) if heading else None
    (out["parked_split_rate"], out["parked_split_worst_object"], out["parked_objects"],
     out["parked_objects_over_5pct"]) = split_rates(
        frames_gt, frames_det, lambda o: o["label"] in veh and math.hypot(o.get("vx", 0), o.get("vy", 0)) < 0.1)
    if frames_static and any(frames_static):
        (out["hedge_split_rate"], out["hedge_split_worst_object"], out["hedge_objects"],
         out["hedge_objects_over_5pct"]) = split_rates(frames_static, frames_det, lambda o: True)
    return out


def object_points_kept(counts, bottoms, min_height=0.3):
    """Of the road-user points (label >= 1000) more than min_height above their ground-truth
    box's bottom, the fraction that ground removal left non-ground. counts: per sweep
    {'points_ground': (..., heights), 'points_nonground': (..., heights)} with heights
    {label: [[z_cm, n], ...]} (z floored to whole cm, cloud frame); bottoms: per sweep
    {label: box bottom z in the cloud frame}. A 1 cm bin counts when its lower edge is above
    bottom + min_height. Points of labels without a box in that sweep are skipped."""
    kept = above = 0
    for c, bot in zip(counts, bottoms):
        for topic, is_kept in (("points_nonground", True), ("points_ground", False)):
            entry = c.get(topic)
            if entry is None or len(entry) < 4:
                continue
            for label, bins in entry[3].items():
                b = bot.get(int(label))
                if b is None:
                    continue
                n = sum(cnt for zc, cnt in bins if zc * 0.01 > b + min_height)
                above += n
                kept += n if is_kept else 0
    return {"object_points_kept": kept / above if above else None, "object_points_above": above}
