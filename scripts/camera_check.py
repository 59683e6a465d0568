#!/usr/bin/env python3
"""Checks the camera geometry that CameraOverlayNodelet and ImageMaskFilterNodelet rely on.

  camera_check.py --kitti DIR [--seq 0000]      labelled 3D boxes vs the labels' own 2D boxes
  camera_check.py --bag X.bag [--dilation 4]    simulator: ground truth vs instance masks, and
                                                the mask filter's point survival
  (both may be given; the last output line is one JSON object with every number)

KITTI: every labelled 3D box (not DontCare) goes into the Velodyne frame with the project's
reader (lidar_tracking_eval.kitti.label_to_box), its 8 corners through T_cam_velo and the
camera-2 offset of P2 into camera 2 and through its K: the same chain the KITTI bag's tf tree and
CameraInfo give the overlay nodelet. The projected box (min / max of the corners, clipped to the
image) is compared with the label's 2D box: corner error = distance of the top-left and of the
bottom-right corners, in pixels. Boxes with a corner behind the camera are skipped.

Simulator bag: per camera frame, each ground-truth box (odom) goes through tf (odom -> base_link
at the image stamp, base_link -> camera_front) and the CameraInfo (K, plumb_bob D) into the
image; its rectangle is compared with the bounding rectangle of the instance-mask pixels of that
object (IoU). "Unoccluded": the projected rectangle lies inside the image, no nearer object's
projected rectangle overlaps it, no static-structure lidar point of the same stamp projects inside
it nearer than the box, and both the projection and the mask are at least --min-px
pixels tall. Mask filter: the sweep's points go into the camera (base_link -> lidar,
base_link -> camera_front), and a point in the image survives when its pixel is set in the mask
dilated by --dilation pixels (a square, as keepMaskFromInstances does); survival is reported for
the points in the camera's view, by ground-truth label (>= 1000 object, 2 or 500-999 static (hedges
carry their own labels), 1 ground).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from lidar_tracking_eval import kitti  # noqa: E402
from lidar_tracking_eval.geometry import inv_tf, make_tf  # noqa: E402
from lidar_tracking_eval.sequence import CLASS_NAMES  # noqa: E402

POINT_DTYPE = np.dtype({"names": ["x", "y", "z", "intensity", "ring", "label"],
                        "formats": ["<f4", "<f4", "<f4", "<f4", "<u2", "<u4"],
                        "offsets": [0, 4, 8, 12, 16, 20], "itemsize": 24})


def is_static(label):
    """Static structure: label 2, or 500 + k for a simulated hedge k (point_types.h)."""
    return (label == 2) | ((label >= 500) & (label < 1000))


def box_corners(cx, cy, cz, yaw, length, width, height):
    """8 corners (8, 3) of an upright box about its centre, yawed about z."""
    sx = np.array([1, 1, 1, 1, -1, -1, -1, -1]) * length / 2
    sy = np.array([1, 1, -1, -1, 1, 1, -1, -1]) * width / 2
    sz = np.array([1, -1, 1, -1, 1, -1, 1, -1]) * height / 2
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([cx + c * sx - s * sy, cy + s * sx + c * sy, cz + sz], axis=1)


def transform(T, pts):
    return pts @ T[:3, :3].T + T[:3, 3]


def project(K, D, cam):
    """Pinhole + plumb_bob (k1 k2 p1 p2 k3) projection of camera-frame points (N, 3) -> (N, 2)."""
    x, y = cam[:, 0] / cam[:, 2], cam[:, 1] / cam[:, 2]
    d = list(D) + [0.0] * (5 - len(D))
    k1, k2, p1, p2, k3 = d[:5]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 ** 3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.stack([K[0, 0] * xd + K[0, 1] * yd + K[0, 2], K[1, 1] * yd + K[1, 2]], axis=1)


def rect_of(px, width, height):
    """Bounds (x0, y0, x1, y1) of pixel coordinates, clipped to the image."""
    x0, y0 = px.min(axis=0)
    x1, y1 = px.max(axis=0)
    return (max(0.0, x0), max(0.0, y0), min(width - 1.0, x1), min(height - 1.0, y1))


def iou(a, b):
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def dilate(mask, d):
    """Square dilation by d pixels of a boolean image (numpy only)."""
    out = mask.copy()
    for axis in (0, 1):
        grown = out.copy()
        for k in range(1, d + 1):
            shifted = np.zeros_like(out)
            if axis == 0:
                shifted[k:] |= out[:-k]
                shifted[:-k] |= out[k:]
            else:
                shifted[:, k:] |= out[:, :-k]
                shifted[:, :-k] |= out[:, k:]
            grown |= shifted
        out = grown
    return out


def stats(values):
    v = np.asarray(values, float)
    if v.size == 0:
        return {"n": 0}
    return {"n": int(v.size), "mean": float(v.mean()), "median": float(np.median(v)),
            "p95": float(np.percentile(v, 95)), "min": float(v.min()), "max": float(v.max())}


def label_flags(path):
    """(truncated, occluded) per line number of a KITTI label file (the reader drops them)."""
    flags = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if len(tok) >= 6:
                flags[n] = (float(tok[3]), int(float(tok[4])))
    return flags


def check_kitti(root, seq, width, height):
    calib = kitti.read_calib(os.path.join(root, "calib", seq + ".txt"))
    label_path = os.path.join(root, "label_02", seq + ".txt")
    labels = kitti.read_labels(label_path)
    flags = label_flags(label_path)
    T_cam_velo = kitti.cam_from_velo(calib)
    T_velo_cam = inv_tf(T_cam_velo)
    K = calib["P2"][:, :3]
    t2 = np.linalg.solve(K, calib["P2"][:, 3])
    T_cam2_velo = make_tf(t=t2) @ T_cam_velo
    errors, clean, skipped = [], [], 0
    for frame in sorted(labels):
        for row in labels[frame]:
            if row["type"] == "DontCare":
                continue
            b = kitti.label_to_box(row, T_velo_cam)
            cam = transform(T_cam2_velo, box_corners(b.x, b.y, b.z, b.yaw, b.length, b.width, b.height))
            if (cam[:, 2] <= 0.1).any():
                skipped += 1
                continue
            r = rect_of(project(K, [], cam), width, height)
            x1, y1, x2, y2 = row["bbox"]
            e = 0.5 * (math.hypot(r[0] - x1, r[1] - y1) + math.hypot(r[2] - x2, r[3] - y2))
            errors.append(e)
            truncated, occluded = flags.get(row["line"], (1.0, 3))
            if truncated == 0 and occluded == 0:
                clean.append(e)
    out = {"boxes": len(errors), "skipped_behind": skipped, "corner_error_px": stats(errors),
           "corner_error_px_unoccluded_untruncated": stats(clean)}
    print("KITTI %s: %d labelled boxes projected (%d with a corner behind the camera skipped)" %
          (seq, len(errors), skipped))
    for name, s in (("all", out["corner_error_px"]), ("unoccluded, untruncated", out["corner_error_px_unoccluded_untruncated"])):
        if s["n"]:
            print("  corner error, %s (%d boxes): mean %.2f px, median %.2f, p95 %.2f, max %.2f" %
                  (name, s["n"], s["mean"], s["median"], s["p95"], s["max"]))
    return out


def read_bag(path):
    import rosbag
    from lidar_tracking_eval.loading import TfChain
    tf = TfChain()
    info, masks, gt, clouds = None, {}, {}, {}
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=["/tf", "/tf_static", "/camera_front/camera_info",
                                                       "/camera_front/instance_mask", "/ground_truth/objects",
                                                       "/points"]):
            if topic in ("/tf", "/tf_static"):
                tf.add(msg, topic == "/tf_static")
            elif topic == "/camera_front/camera_info":
                info = msg
            elif topic == "/camera_front/instance_mask":
                if msg.encoding not in ("16UC1", "mono16"):
                    raise SystemExit("%s: instance mask encoding %s, expected 16UC1" % (path, msg.encoding))
                masks[msg.header.stamp.to_nsec()] = np.frombuffer(msg.data, "<u2").reshape(msg.height, msg.width)
            elif topic == "/ground_truth/objects":
                gt[msg.header.stamp.to_nsec()] = msg.objects
            elif topic == "/points":
                if msg.point_step != 24:
                    raise SystemExit("%s: /points point_step %d, expected the simulator's 24" % (path, msg.point_step))
                clouds[msg.header.stamp.to_nsec()] = np.frombuffer(msg.data, POINT_DTYPE)
    if info is None or not masks:
        raise SystemExit("%s: no /camera_front/camera_info or /camera_front/instance_mask (made with --no-camera?)" % path)
    return tf, info, masks, gt, clouds


# View angle bins (deg between heading and camera ray): a box-shaped object's silhouette fills its
# projected box from every side; a person's (limbs and torso inside the box) only end-on.
VIEW_BINS = ("end-on 0-30", "oblique 30-60", "broadside 60-90")


def check_bag(path, dilation, min_px, min_depth=0.5):
    tf, info, masks, gt, clouds = read_bag(path)
    K = np.array(info.K).reshape(3, 3)
    D = list(info.D)
    W, H = info.width, info.height
    T_base_cam = tf.static["camera_front"]
    T_cam_lidar = inv_tf(T_base_cam) @ tf.static["lidar"]
    ious, all_ious, counted = [], [], {"object": [0, 0], "static": [0, 0], "ground": [0, 0]}
    sides, coverage = [], []
    by_class, by_view = {}, {}
    frames = 0
    for stamp in sorted(masks):
        mask = masks[stamp]
        T_cam_odom = inv_tf(tf.odom_base(stamp * 1e-9) @ T_base_cam)
        cam_xy = inv_tf(T_cam_odom)[:2, 3]
        static_px = None  # static-structure lidar points in the image: (u, v, depth)
        if stamp in clouds:
            pts = clouds[stamp]
            st = pts[is_static(pts["label"])]
            cam_st = transform(T_cam_lidar, np.stack([st["x"], st["y"], st["z"]], axis=1).astype(float))
            cam_st = cam_st[cam_st[:, 2] > min_depth]
            static_px = np.column_stack([project(K, D, cam_st), cam_st[:, 2]]) if len(cam_st) else np.zeros((0, 3))
        if stamp in gt:
            frames += 1
            boxes = []
            for o in gt[stamp]:
                c = transform(T_cam_odom, box_corners(o.pose.position.x, o.pose.position.y, o.pose.position.z,
                                                      o.yaw, o.dimensions.x, o.dimensions.y, o.dimensions.z))
                if (c[:, 2] <= min_depth).any():
                    continue
                px = project(K, D, c)
                inside = (px[:, 0] >= 0).all() and (px[:, 1] >= 0).all() and (px[:, 0] <= W - 1).all() and \
                    (px[:, 1] <= H - 1).all()
                r = rect_of(px, W, H)
                if r[2] <= r[0] or r[3] <= r[1]:
                    continue
                # View angle: between the object's heading and the ray from the camera to it,
                # folded to [0, 90] deg (0 end-on, 90 broadside).
                ray = np.array([o.pose.position.x, o.pose.position.y]) - cam_xy
                view = math.degrees(math.atan2(ray[1], ray[0]) - o.yaw) % 180.0
                boxes.append((o.id, r, float(c[:, 2].min()), inside, CLASS_NAMES.get(o.label, str(o.label)),
                              min(view, 180.0 - view)))
            for oid, r, depth, inside, cls, view in boxes:
                ys, xs = np.nonzero(mask == oid)
                if xs.size == 0:
                    continue
                # Pixel (u, v) covers [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5] and is set when the ray
                # through its centre hits the object, so the mask's extent as an area is its pixel
                # centres grown by half a pixel; the projected rectangle is continuous already
                # (on average a set pixel centre lies half a pixel inside the silhouette's edge).
                m = (float(xs.min()) - 0.5, float(ys.min()) - 0.5, float(xs.max()) + 0.5, float(ys.max()) + 0.5)
                value = iou(r, m)
                all_ious.append(value)
                occluded = any(d2 < depth and iou(r, r2) > 0 for o2, r2, d2, _, _, _ in boxes if o2 != oid)
                if static_px is not None and not occluded:
                    # Static structure (a pole, a parked trailer's edge, a wall) in front of the
                    # object occludes it too: a static lidar point nearer than the box, inside it.
                    u, v, d = static_px[:, 0], static_px[:, 1], static_px[:, 2]
                    occluded = bool(np.any((d < depth) & (u > r[0] + 1) & (u < r[2] - 1) & (v > r[1] + 1) & (v < r[3] - 1)))
                tall = (r[3] - r[1]) >= min_px and (m[3] - m[1]) >= min_px
                if inside and not occluded and tall:
                    ious.append(value)
                    by_class.setdefault(cls, []).append(value)
                    by_view.setdefault(cls, {}).setdefault(VIEW_BINS[min(int(view // 30), 2)], []).append(value)
                    # Signed side offsets mask - projection (left, top, right, bottom), pixels.
                    sides.append([m[0] - r[0], m[1] - r[1], m[2] - r[2], m[3] - r[3]])
                    coverage.append(float(np.mean((xs >= r[0] - 0.5) & (xs <= r[2] + 0.5) &
                                                  (ys >= r[1] - 0.5) & (ys <= r[3] + 0.5))))
        if stamp in clouds:
            pts = clouds[stamp]
            xyz = np.stack([pts["x"], pts["y"], pts["z"]], axis=1).astype(float)
            cam = transform(T_cam_lidar, xyz)
            front = cam[:, 2] > min_depth
            px = np.full((len(pts), 2), -1.0)
            px[front] = project(K, D, cam[front])
            u, v = np.rint(px[:, 0]).astype(int), np.rint(px[:, 1]).astype(int)
            seen = front & (u >= 0) & (v >= 0) & (u < W) & (v < H)
            keep = dilate(mask != 0, dilation)
            kept = np.zeros(len(pts), bool)
            kept[seen] = keep[v[seen], u[seen]]
            label = pts["label"]
            for name, sel in (("object", label >= 1000), ("static", is_static(label)), ("ground", label == 1)):
                counted[name][0] += int((seen & sel).sum())
                counted[name][1] += int((kept & sel).sum())
    survival = {k: (v[1] / v[0] if v[0] else None) for k, v in counted.items()}
    out = {"frames": frames, "iou_unoccluded": stats(ious), "iou_all_visible": stats(all_ious),
           "iou_unoccluded_fraction_ge_0_9": (float(np.mean(np.asarray(ious) >= 0.9)) if ious else None),
           "iou_unoccluded_by_class": {k: stats(v) for k, v in sorted(by_class.items())},
           "iou_unoccluded_by_class_view": {k: {b: stats(v[b]) for b in VIEW_BINS if b in v}
                                            for k, v in sorted(by_view.items())},
           "side_offset_px_unoccluded": ({k: float(v) for k, v in zip(("left", "top", "right", "bottom"),
                                                                      np.mean(sides, axis=0))} if sides else None),
           "mask_inside_box_unoccluded": stats(coverage),
           "dilation_px": dilation, "points_in_view": {k: v[0] for k, v in counted.items()},
           "survival": survival}
    s = out["iou_unoccluded"]
    print("simulator %s: %d camera frames" % (os.path.basename(path), frames))
    if s["n"]:
        print("  box vs mask IoU, unoccluded (%d boxes): mean %.3f, median %.3f, min %.3f; %.1f %% >= 0.9" %
              (s["n"], s["mean"], s["median"], s["min"], 100 * out["iou_unoccluded_fraction_ge_0_9"]))
    for cls, st in out["iou_unoccluded_by_class"].items():
        print("    %-10s (%d boxes): mean %.3f, median %.3f, min %.3f; by view angle: %s" %
              (cls, st["n"], st["mean"], st["median"], st["min"],
               ", ".join("%s %.3f (%d)" % (b, v["mean"], v["n"])
                         for b, v in out["iou_unoccluded_by_class_view"][cls].items())))
    if sides:
        o = out["side_offset_px_unoccluded"]
        print("  mean side offset mask - projected box (px): left %+.2f, top %+.2f, right %+.2f, bottom %+.2f; "
              "mask pixels inside the box: mean %.4f" % (o["left"], o["top"], o["right"], o["bottom"],
                                                         out["mask_inside_box_unoccluded"]["mean"]))
    if out["iou_all_visible"]["n"]:
        print("  box vs mask IoU, every object with mask pixels (%d): mean %.3f" %
              (out["iou_all_visible"]["n"], out["iou_all_visible"]["mean"]))
    for k in ("object", "static", "ground"):
        if survival[k] is not None:
            print("  mask filter (dilation %d px): %.1f %% of %d %s points in view survive" %
                  (dilation, 100 * survival[k], counted[k][0], k))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kitti", help="KITTI tracking root (calib/, label_02/)")
    ap.add_argument("--seq", default="0000")
    ap.add_argument("--image-size", default="%dx%d" % kitti.DEFAULT_IMAGE_SIZE, help="KITTI image WxH")
    ap.add_argument("--bag", help="simulator bag with /camera_front/* and /ground_truth/objects")
    ap.add_argument("--dilation", type=int, default=4, help="mask dilation (px), as the nodelet's dilation_px")
    ap.add_argument("--min-px", type=int, default=20, help="smallest box / mask height counted as unoccluded (px)")
    a = ap.parse_args()
    if not a.kitti and not a.bag:
        ap.error("give --kitti DIR and/or --bag BAG")
    result = {}
    if a.kitti:
        if not os.path.isdir(os.path.join(a.kitti, "label_02")):
            print("camera_check: no KITTI labels under %s" % a.kitti, file=sys.stderr)
            return 2
        w, h = (int(v) for v in a.image_size.lower().split("x"))
        result["kitti"] = check_kitti(a.kitti, a.seq, w, h)
    if a.bag:
        if not os.path.isfile(a.bag):
            print("camera_check: no bag %s" % a.bag, file=sys.stderr)
            return 2
        result["simulator"] = check_bag(a.bag, a.dilation, a.min_px)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
