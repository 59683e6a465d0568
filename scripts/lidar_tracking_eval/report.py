"""Outputs of an evaluation: table text, PNG plots, KITTI tracking results file."""
import math
import os

import numpy as np

from .geometry import inv_tf

KITTI_TYPES = {0: "Misc", 1: "Car", 2: "Truck", 3: "Tram", 4: "Cyclist", 5: "Pedestrian"}


def _fmt(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, int):
        return str(v)
    return ("%." + str(nd) + "f") % v


def table(result, details, run, matcher):
    lines = []
    lines.append("lidar_tracking evaluation: %s (%s), %d sweeps in, %d tracks messages out"
                 % (run.info.get("sequence", os.path.basename(run.report.get("bag", "?"))), run.dataset,
                    result["frames_in"] or 0, result["frames_out"] or 0))
    lines.append("matching: %s, threshold %s; range <= %.0f m; GT with >= %d points%s"
                 % (matcher.mode, matcher.threshold, run.range_max, run.min_points,
                    "; front camera FOV only, DontCare not counted" if run.fov else ""))
    lines.append("")
    lines.append("%-11s %7s %7s %7s %6s %6s %5s %5s %5s %6s %6s %6s" % (
        "tracking", "MOTA", "MOTP", "HOTA", "IDS", "FRAG", "MT", "ML", "GTid", "GT", "FP", "FN"))
    for g in ("vehicle", "pedestrian", "cyclist", "all"):
        d = details["tracking"].get(g)
        if d is None:
            lines.append("%-11s %7s" % (g, "no ground truth"))
            continue
        lines.append("%-11s %7s %7s %7s %6d %6d %5d %5d %5d %6d %6d %6d" % (
            g, _fmt(d["MOTA"]), _fmt(d["MOTP"]), _fmt(d["HOTA"]), d["IDS"], d["FRAG"], d["MT"], d["ML"],
            d["GT_IDS"], d["GT"], d["FP"], d["FN"]))
    lines.append("(all = class-agnostic: every GT and every track regardless of class; not in the JSON)")
    lines.append("")
    det = details["detection"]
    lines.append("detection (within 1 m): recall %s  precision %s  heading error median %s deg  (%d TP / %d GT / %d det)"
                 % (_fmt(det["recall"]), _fmt(det["precision"]), _fmt(det["heading_err_deg_median"], 1),
                    det["tp"], det["gt"], det["detections"]))
    dt = details.get("detection_targets")
    if dt:
        lines.append("detection targets (within 2 m): vehicle recall <= 40 m %s (as vehicle %s, %d GT)  road users >= 30 pts %s (%d GT)  "
                     "vehicle heading >= 100 pts %s deg  parked split rate %s (worst object %s, %d objects, %d over 5%%)"
                     % (_fmt(dt["vehicle_recall_40m"]), _fmt(dt["vehicle_recall_40m_as_vehicle"]), dt["vehicle_gt_40m"],
                        _fmt(dt["road_user_recall_30pts"]), dt["road_user_gt_30pts"],
                        _fmt(dt["vehicle_heading_err_deg_median_100pts"], 1), _fmt(dt["parked_split_rate"]),
                        _fmt(dt["parked_split_worst_object"]), dt["parked_objects"], dt["parked_objects_over_5pct"]))
        if "hedge_split_rate" in dt:
            lines.append("  hedges (simulated, >= 30 pts): split rate %s (worst hedge %s, %d hedges, %d over 5%%)"
                         % (_fmt(dt["hedge_split_rate"]), _fmt(dt["hedge_split_worst_object"]), dt["hedge_objects"],
                            dt["hedge_objects_over_5pct"]))
    st = details["state"]
    lines.append("state of confirmed tracks vs %s truth (%d samples): speed RMSE %s m/s  velocity RMSE %s m/s  "
                 "yaw error median %s deg  yaw-rate RMSE %s rad/s"
                 % ("exact simulator" if run.state_truth == "exact" else "finite-difference (labelled positions)",
                    st["samples"], _fmt(st["speed_rmse"]), _fmt(st["velocity_rmse"]), _fmt(st["yaw_err_deg_median"], 1),
                    _fmt(st["yaw_rate_rmse"])))
    lines.append("  vehicles only: speed RMSE %s m/s  yaw-rate RMSE %s rad/s;  moving vehicles (> 1 m/s): heading error "
                 "median %s deg;  parked vehicles (< 0.1 m/s): reported speed median %s, p95 %s m/s"
                 % (_fmt(st.get("vehicle_speed_rmse")), _fmt(st.get("vehicle_yaw_rate_rmse")),
                    _fmt(st.get("moving_vehicle_yaw_err_deg_median"), 1),
                    _fmt(st.get("parked_vehicle_speed_median")), _fmt(st.get("parked_vehicle_speed_p95"))))
    gr = result["ground"]
    lines.append("ground segmentation (per-point labels): precision %s  recall %s  F1 %s"
                 % (_fmt(gr["precision"]), _fmt(gr["recall"]), _fmt(gr["f1"])) if gr["f1"] is not None else
                 "ground segmentation: no per-point ground labels in this bag")
    if gr.get("object_points_kept") is not None:
        lines.append("object points kept (road-user points > 0.3 m above their box bottom left non-ground): %s of %d"
                     % (_fmt(gr["object_points_kept"]), gr["object_points_above"]))
    missing = run.report.get("missing_stamps") or []
    if missing:
        lines.append("WARNING: %d sweeps gave no tracks message within the timeout: %s" % (len(missing), missing[:10]))
    return "\n".join(lines)


def plots(run, det_samples, state_samples, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = []
    fig, ax = plt.subplots(figsize=(9, 9))
    ego = np.array([T[:3, 3] for T in run.ego])
    if len(ego):
        ax.plot(ego[:, 0], ego[:, 1], "k-", lw=2, label="ego")
    gt_tr, trk_tr = {}, {}
    for k, gts in enumerate(run.frames_gt):
        for g in gts:
            if g["care"]:
                gt_tr.setdefault(g["id"], []).append((g["x"], g["y"]))
        for t in run.frames_trk[k] or []:
            if t["in_region"] and t["state"] != 0:
                trk_tr.setdefault(t["id"], []).append((t["x"], t["y"]))
    for i, (tid, p) in enumerate(sorted(gt_tr.items())):
        p = np.array(p)
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:green", lw=4, alpha=0.4, label="ground truth" if i == 0 else None)
    for i, (tid, p) in enumerate(sorted(trk_tr.items())):
        p = np.array(p)
        ax.plot(p[:, 0], p[:, 1], ".-", ms=3, lw=1, label="tracks (confirmed)" if i == 0 else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x in odom (m)")
    ax.set_ylabel("y in odom (m)")
    ax.set_title("Bird's-eye trajectories (evaluated region)")
    ax.legend(loc="best")
    f = os.path.join(out_dir, "trajectories_bev.png")
    fig.savefig(f, dpi=100)
    plt.close(fig)
    files.append(f)

    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, samples, title, ylabel in (
            (axes[0], [(r, e) for r, e in det_samples], "detections: centre error vs range", "BEV centre error (m)"),
            (axes[1], [(r, e) for r, _, e in state_samples], "confirmed tracks: velocity error vs range",
             "velocity error (m/s)")):
        if samples:
            a = np.array(samples)
            ax.scatter(a[:, 0], a[:, 1], s=6, alpha=0.5)
            edges = np.arange(0, run.range_max + 10, 10)
            mids, med = [], []
            for lo, hi in zip(edges, edges[1:]):
                m = (a[:, 0] >= lo) & (a[:, 0] < hi)
                if m.any():
                    mids.append((lo + hi) / 2)
                    med.append(np.median(a[m, 1]))
            ax.plot(mids, med, "r-o", label="median per 10 m")
            ax.legend()
        ax.set_title(title)
        ax.set_xlabel("range from the lidar (m)")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    f = os.path.join(out_dir, "error_vs_range.png")
    fig.tight_layout()
    fig.savefig(f, dpi=100)
    plt.close(fig)
    files.append(f)
    return files


def kitti_results(run, path):
    """Tracks (confirmed and coasting, in the evaluated region) in the KITTI tracking results
    format: frame id type trunc occ alpha x1 y1 x2 y2 h w l x y z ry score, camera coordinates
    (KITTI: rectified camera 0; other data: camera_front, or base_link when there is no camera)."""
    has_cam = "camera_front" in run.tf.static
    off = np.array(run.info.get("kitti_cam0_from_camera_front", [0.0, 0.0, 0.0]))
    P = np.array(run.camera.P).reshape(3, 4) if run.camera is not None else None
    rows = 0
    with open(path, "w") as f:
        for k, trks in enumerate(run.frames_trk):
            if not trks:
                continue
            T_ob = run.ego[k]
            T_oc = T_ob @ run.tf.static["camera_front"] if has_cam else T_ob
            T_co = inv_tf(T_oc)
            for t in trks:
                if not t["in_region"] or t["state"] == 0:
                    continue
                c = T_co @ np.array([t["x"], t["y"], t["z"], 1.0])
                d = T_co[:3, :3] @ np.array([math.cos(t["yaw"]), math.sin(t["yaw"]), 0.0])
                if has_cam:
                    ry = math.atan2(-d[2], d[0])
                    x, y, z = c[0] + off[0], c[1] + off[1] + t["h"] / 2.0, c[2] + off[2]
                    alpha = math.atan2(math.sin(ry - math.atan2(x, z)), math.cos(ry - math.atan2(x, z)))
                else:
                    ry, (x, y, z), alpha = math.atan2(d[1], d[0]), c[:3], -10.0
                box = (-1.0, -1.0, -1.0, -1.0)
                if P is not None and c[2] > 0.1:
                    pts = []
                    for sx in (-0.5, 0.5):
                        for sy in (-0.5, 0.5):
                            for sz in (-0.5, 0.5):
                                cs, sn = math.cos(t["yaw"]), math.sin(t["yaw"])
                                p = np.array([t["x"] + cs * sx * t["l"] - sn * sy * t["w"],
                                              t["y"] + sn * sx * t["l"] + cs * sy * t["w"], t["z"] + sz * t["h"], 1.0])
                                q = T_co @ p
                                if q[2] > 0.1:
                                    uvw = P @ q
                                    pts.append((uvw[0] / uvw[2], uvw[1] / uvw[2]))
                    if pts:
                        a = np.array(pts)
                        W, H = run.camera.width, run.camera.height
                        box = (max(0.0, a[:, 0].min()), max(0.0, a[:, 1].min()), min(W - 1.0, a[:, 0].max()),
                               min(H - 1.0, a[:, 1].max()))
                frame = run.info.get("first_frame", 0) + k
                f.write("%d %d %s -1 -1 %.6f %.2f %.2f %.2f %.2f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n" % (
                    frame, t["id"], KITTI_TYPES.get(t["label"], "Misc"), alpha, box[0], box[1], box[2], box[3],
                    t["h"], t["w"], t["l"], x, y, z, ry, t["score"]))
                rows += 1
    return rows
