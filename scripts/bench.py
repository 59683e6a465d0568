#!/usr/bin/env python3
"""make bench: times lidar_tracking's stages against the classic PCL pipeline and scikit-learn DBSCAN.

Runs the C++ tool bench_pipeline (our stages, PCL SACSegmentation + EuclideanClusterExtraction,
the agreement check, the tracker micro-benchmark and the scaling run), then times scikit-learn's
DBSCAN on the non-ground points the tool exported, draws the scaling plot and prints one JSON
object as the very last line of output. See docs/benchmark.md.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

# One core for every library that could spread out (numpy's BLAS, OpenMP in scikit-learn).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402

# Targets from the issues, checked (informationally) at the end: (label, key, comparison, limit).
TARGETS = [
    ("ground <= 3 ms median (issue 5)", "ground_ms", "<=", 3.0),
    ("front end <= 10 ms median (issue 6)", "front_end_ms", "<=", 10.0),
    ("clustering >= 30x faster than PCL (issue 6)", "speedup_cluster_vs_pcl", ">=", 30.0),
    ("ground >= 3x faster than PCL plane RANSAC (issue 5)", "speedup_ground_vs_pcl", ">=", 3.0),
    ("ARI vs PCL >= 0.98 on every PCL sweep (issue 6)", "ari_vs_pcl", ">=", 0.98),
    ("tracker update, 100 objects <= 1 ms median (issue 7)", "tracker_100_objects_ms", "<=", 1.0),
]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, help="KITTI tracking folder (velodyne/SEQ/*.bin)")
    p.add_argument("--seq", default="0000")
    p.add_argument("--ws", required=True, help="catkin workspace holding devel/lib/lidar_tracking/bench_pipeline")
    p.add_argument("--out", required=True, help="output folder (JSON, CSV, plot, exported points)")
    p.add_argument("--pcl-every", type=int, default=10, help="PCL runs on every K-th sweep only (default 10)")
    p.add_argument("--repeat", type=int, default=3, help="timed runs per sweep, fastest counts (default 3)")
    p.add_argument("--sklearn-sweeps", type=int, default=3, help="sweeps DBSCAN is timed on (default 3)")
    p.add_argument("--scaling-sizes", default="10000,20000,50000,100000,200000,500000,1000000")
    p.add_argument("--pcl-scaling-max", type=int, default=200000)
    p.add_argument("--max-sweeps", type=int, default=0, help="only the first N sweeps (0 = all)")
    return p.parse_args()


def fmt(v, digits=2):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v:.{digits}f}"


def ratio(a, b):
    if a is None or b is None or not b or not math.isfinite(a) or not math.isfinite(b):
        return None
    return a / b


def run_cpp(args):
    exe = os.path.join(args.ws, "devel", "lib", "lidar_tracking", "bench_pipeline")
    if not os.access(exe, os.X_OK):
        sys.exit(f"bench: {exe} not found; run `make build WS={args.ws}` first")
    cmd = [exe, "--data", args.data, "--seq", args.seq, "--out", args.out, "--repeat", str(args.repeat),
           "--pcl-every", str(args.pcl_every), "--export", str(args.sklearn_sweeps),
           "--scaling-sizes", args.scaling_sizes or "none", "--pcl-scaling-max", str(args.pcl_scaling_max)]
    if args.max_sweeps > 0:
        cmd += ["--max-sweeps", str(args.max_sweeps)]
    sys.stdout.flush()
    rc = subprocess.call(cmd)
    if rc != 0:
        sys.exit(f"bench: bench_pipeline failed with exit code {rc}")
    with open(os.path.join(args.out, "bench_cpp.json")) as f:
        return json.load(f)


def singleton_noise(labels):
    """DBSCAN marks noise -1: give every noise point a label of its own, as the C++ side does."""
    labels = np.asarray(labels, dtype=np.int64).copy()
    noise = labels < 0
    labels[noise] = labels.max(initial=-1) + 1 + np.arange(int(noise.sum()))
    return labels


def run_sklearn(exports):
    """DBSCAN(eps 0.5, min_samples 5) on the exported non-ground clouds: times and agreement."""
    try:
        from sklearn.cluster import DBSCAN
        from sklearn.metrics import adjusted_rand_score
    except ImportError as e:
        print(f"scikit-learn not available ({e}): sklearn_dbscan is null")
        return None
    if not exports:
        return None
    print(f"\nscikit-learn DBSCAN (eps 0.5, min_samples 5, one thread) on {len(exports)} sweeps' non-ground points")
    times, ari_ours, ari_check = [], [], []
    warm = np.load(exports[0]["points"])[:2000]
    DBSCAN(eps=0.5, min_samples=5).fit(warm)  # warm-up: imports, tree code paths
    for e in exports:
        pts = np.load(e["points"]).astype(np.float64)
        ours = np.load(e["ours"])
        pcl = np.load(e["pcl"])
        t0 = time.perf_counter()
        labels = DBSCAN(eps=0.5, min_samples=5).fit(pts).labels_
        ms = 1000.0 * (time.perf_counter() - t0)
        times.append(ms)
        ari_ours.append(adjusted_rand_score(ours, singleton_noise(labels)))
        # Cross-check of the C++ ARI against scikit-learn's on the very same labelings.
        ari_check.append(abs(adjusted_rand_score(ours, pcl) - e["ari_vs_pcl"]))
        print(f"  sweep {e['sweep']:3d}: {len(pts)} points, DBSCAN {ms:8.1f} ms, "
              f"ARI(ours, DBSCAN) {ari_ours[-1]:.4f}")
    print(f"  C++ ARI vs scikit-learn adjusted_rand_score on the same labels: max |diff| {max(ari_check):.2e}")
    return {"cluster_ms": float(np.median(times)), "cluster_p95_ms": float(np.percentile(times, 95)),
            "sweeps": len(times), "ari_vs_ours": float(min(ari_ours)),
            "ari_cpp_vs_sklearn_max_abs_diff": float(max(ari_check))}


def plot_scaling(rows, pcl_max, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"matplotlib not available ({e}): no scaling plot")
        return None
    pts = [r["points_per_sweep"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    ax.loglog(pts, [r["ours_total_ms"] for r in rows], "o-", label="ours: whole pipeline (prefilter..track)")
    ax.loglog(pts, [r["ours_cluster_ms"] for r in rows], "s-", label="ours: clustering")
    pcl = [(r["points_per_sweep"], r["pcl_cluster_ms"]) for r in rows if r["pcl_cluster_ms"] is not None]
    if pcl:
        ax.loglog(*zip(*pcl), "^-", label=f"PCL EuclideanClusterExtraction (to {pcl_max // 1000}k points)")
    ax.axvline(120000, color="grey", lw=0.8, ls=":")
    ax.text(125000, ax.get_ylim()[0] * 1.5, "KITTI sweep", color="grey", fontsize=8)
    ax.set_xlabel("points per sweep (KITTI sweeps resampled)")
    ax.set_ylabel("time per sweep (ms, one core)")
    ax.set_title("lidar_tracking scaling vs PCL (tolerance 0.5 m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def main():
    args = parse_args()
    started = time.monotonic()
    os.makedirs(args.out, exist_ok=True)
    load = os.getloadavg()[0]
    print(f"bench: load average {load:.2f} on {os.cpu_count()} cores at start (timings are wall clock, steady_clock)")
    cpp = run_cpp(args)
    sk = run_sklearn(cpp["exports"])

    ours, sub, pcl = cpp["ours"], cpp["ours_on_pcl_sweeps"], cpp["pcl_baseline"]
    med = lambda d: d["median"]  # noqa: E731
    p95 = lambda d: d["p95"]  # noqa: E731
    result = {
        "points_per_sweep": int(round(med(cpp["points_per_sweep"]))),
        "ours": {
            "prefilter_ms": med(ours["prefilter_ms"]), "ground_ms": med(ours["ground_ms"]),
            "cluster_ms": med(ours["cluster_ms"]), "boxes_ms": med(ours["boxes_ms"]),
            "track_ms": med(ours["track_ms"]), "total_ms": med(ours["total_ms"]),
            "front_end_ms": med(ours["front_end_ms"]),
            "prefilter_p95_ms": p95(ours["prefilter_ms"]), "ground_p95_ms": p95(ours["ground_ms"]),
            "cluster_p95_ms": p95(ours["cluster_ms"]), "boxes_p95_ms": p95(ours["boxes_ms"]),
            "track_p95_ms": p95(ours["track_ms"]), "total_p95_ms": p95(ours["total_ms"]),
            "ground_plane_ransac_ms": med(ours["ground_plane_ransac_ms"]),
            "ground_both_clouds_ms": med(ours["ground_both_clouds_ms"]),
            "ground_grid_ms": med(ours["ground_grid_ms"]),
        },
        "pcl_baseline": {
            "ground_ms": med(pcl["ground_ms"]), "cluster_ms": med(pcl["cluster_ms"]), "total_ms": med(pcl["total_ms"]),
            "ground_p95_ms": p95(pcl["ground_ms"]), "cluster_p95_ms": p95(pcl["cluster_ms"]),
            "total_p95_ms": p95(pcl["total_ms"]), "sweeps": len(cpp["pcl_sweeps"]), "every_nth_sweep": cpp["pcl_every"],
        },
        "sklearn_dbscan": sk if sk else {"cluster_ms": None},
        # Ratios on the same (PCL) subset of sweeps; ours total includes prefilter, boxes and track,
        # which PCL's total (ground + cluster) does not.
        "speedup_total_vs_pcl": ratio(med(pcl["total_ms"]), med(sub["total_ms"])),
        "speedup_ground_vs_pcl": ratio(med(pcl["ground_ms"]), med(sub["ground_ms"])),
        "speedup_cluster_vs_pcl": ratio(med(pcl["cluster_ms"]), med(sub["cluster_ms"])),
        "speedup_cluster_vs_sklearn": ratio(sk["cluster_ms"], med(ours["cluster_ms"])) if sk else None,
        "ari_vs_pcl": min(cpp["ari_vs_pcl"]) if cpp["ari_vs_pcl"] else None,
        "ari_vs_pcl_mean": float(np.mean(cpp["ari_vs_pcl"])) if cpp["ari_vs_pcl"] else None,
        # The clusters after the detection stage's joins (fragments of one car, pieces of one
        # hedge behind an occluder), which PCL's clustering does not do.
        "ari_after_joins_vs_pcl": min(cpp["ari_after_joins_vs_pcl"]) if cpp.get("ari_after_joins_vs_pcl") else None,
        # scan_line_max_step 0: the default without the scan-line join (its cost and effect).
        "ari_no_scan_line_vs_pcl": min(cpp["ari_no_scan_line_vs_pcl"]) if cpp.get("ari_no_scan_line_vs_pcl") else None,
        "cluster_no_scan_line_ms": cpp["cluster_no_scan_line_ms"]["median"] if cpp.get("cluster_no_scan_line_ms") else None,
        "cluster_on_pcl_sweeps_ms": med(sub["cluster_ms"]),
        # range_factor 0 and no scan-line join: the same grid with a fixed threshold, i.e. exact
        # Euclidean clustering.
        "ari_fixed_threshold_vs_pcl": min(cpp["ari_fixed_threshold_vs_pcl"]) if cpp.get("ari_fixed_threshold_vs_pcl") else None,
        "cluster_fixed_threshold_ms": cpp["cluster_fixed_threshold_ms"]["median"] if cpp.get("cluster_fixed_threshold_ms") else None,
        "tracker_100_objects_ms": med(cpp["tracker_micro"]["update_ms"]),
        "tracker_100_objects_p95_ms": p95(cpp["tracker_micro"]["update_ms"]),
        # Same value from two builds: the same ground masks, clusters and boxes on every sweep.
        "output_checksum": cpp.get("output_checksum"),
        "sweeps": cpp["sweeps"],
        "repeat": cpp["repeat"],
        "load_avg_1min": round(load, 2),
    }

    # Scaling table and plot.
    rows = cpp["scaling"]
    plot = None
    if rows:
        print("\nscaling (medians over resampled sweeps; PCL only up to "
              f"{cpp['scaling_pcl_max_points']} points per sweep)")
        print(f"  {'points':>9} {'non-ground':>10} {'ours total':>11} {'ours clust':>11} {'PCL clust':>10} {'speedup':>8}")
        for r in rows:
            sp = ratio(r["pcl_cluster_ms"], r["ours_cluster_ms"])
            print(f"  {r['points_per_sweep']:>9} {r['nonground_points']:>10.0f} {r['ours_total_ms']:>11.2f} "
                  f"{r['ours_cluster_ms']:>11.2f} {fmt(r['pcl_cluster_ms'], 1):>10} {fmt(sp, 1):>8}")
        plot = plot_scaling(rows, cpp["scaling_pcl_max_points"], os.path.join(args.out, "bench_scaling.png"))
        if plot:
            print(f"scaling plot: {os.path.abspath(plot)}")
    result["scaling"] = [{k: r[k] for k in ("points_per_sweep", "ours_total_ms", "ours_cluster_ms", "pcl_cluster_ms")}
                         for r in rows]
    result["scaling_plot"] = os.path.abspath(plot) if plot else None

    print(f"\nsummary ({result['sweeps']} sweeps of median {result['points_per_sweep']} points; "
          f"PCL on every {cpp['pcl_every']}-th sweep = {len(cpp['pcl_sweeps'])} sweeps; ratios on those sweeps)")
    o = result["ours"]
    print(f"  ours   prefilter {fmt(o['prefilter_ms'])}  ground {fmt(o['ground_ms'])}  cluster {fmt(o['cluster_ms'])}"
          f"  boxes {fmt(o['boxes_ms'])}  track {fmt(o['track_ms'])}  total {fmt(o['total_ms'])} ms")
    print(f"  ours   ground = zone_pca mask + non-ground cloud (the nodelet without a ground subscriber, as PCL's"
          f" ExtractIndices) + the ground grid for the clustering ({fmt(o['ground_grid_ms'])} ms of it); without the"
          f" grid, with the ground cloud too {fmt(o['ground_both_clouds_ms'])} ms; plane_ransac"
          f" {fmt(o['ground_plane_ransac_ms'])} ms")
    print(f"  PCL    ground {fmt(result['pcl_baseline']['ground_ms'])}  cluster {fmt(result['pcl_baseline']['cluster_ms'], 1)}"
          f"  total {fmt(result['pcl_baseline']['total_ms'], 1)} ms")
    print(f"  sklearn DBSCAN cluster {fmt(result['sklearn_dbscan']['cluster_ms'], 1)} ms")
    print(f"  speedup vs PCL: total {fmt(result['speedup_total_vs_pcl'], 1)}x  ground "
          f"{fmt(result['speedup_ground_vs_pcl'], 1)}x  cluster {fmt(result['speedup_cluster_vs_pcl'], 1)}x;"
          f" cluster vs sklearn {fmt(result['speedup_cluster_vs_sklearn'], 0)}x")
    print(f"  ARI ours vs PCL: min {fmt(result['ari_vs_pcl'], 6)} mean {fmt(result['ari_vs_pcl_mean'], 6)};"
          f" without the scan-line join min {fmt(result['ari_no_scan_line_vs_pcl'], 6)}, exact mode (fixed threshold)"
          f" min {fmt(result['ari_fixed_threshold_vs_pcl'], 6)}; after the detection stage's joins min"
          f" {fmt(result['ari_after_joins_vs_pcl'], 6)}")
    print(f"  ours cluster on the PCL sweeps {fmt(result['cluster_on_pcl_sweeps_ms'])} ms, without the scan-line join"
          f" {fmt(result['cluster_no_scan_line_ms'])} ms, exact mode {fmt(result['cluster_fixed_threshold_ms'])} ms")
    print("targets (shared, noisy machine: ratios matter more than absolute times)")
    for label, key, op, limit in TARGETS:
        v = result.get(key, o.get(key))
        if v is None:
            verdict = "n/a"
        else:
            verdict = "met" if (v <= limit if op == "<=" else v >= limit) else "MISSED"
        print(f"  {label:<55} {fmt(v, 3):>10}  {verdict}")
    result["runtime_s"] = round(time.monotonic() - started, 1)
    print(f"bench: {result['runtime_s']} s; details in {os.path.abspath(args.out)}")
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps(result, separators=(",", ":")))


if __name__ == "__main__":
    main()
