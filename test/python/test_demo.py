"""make demo's script end to end on a short generated bag, played at real time through
demo.launch: every sweep in gives one tracks message out, and the outputs are written."""
import csv
import json
import os
import shutil
import subprocess

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def test_every_sweep_of_the_demo_gives_tracks(tmp_path, make_scenario_exe):
    if not shutil.which("roslaunch") or not shutil.which("roscore"):
        pytest.skip("roslaunch / roscore not on PATH (run through make test)")
    bag = tmp_path / "demo-5s.bag"
    subprocess.run([make_scenario_exe, "--preset", "urban_intersection", "--seed", "1", "--duration", "5",
                    "--no-camera", "--out", str(bag)], check=True, stdout=subprocess.DEVNULL, timeout=300)
    out = tmp_path / "demo"
    env = dict(os.environ, BAG=str(bag), DEMO_ROS_PORT="11437")
    p = subprocess.run(["bash", os.path.join(ROOT, "scripts", "run_demo.sh"), str(out)], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=240)
    assert p.returncode == 0, p.stdout[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    # 5 s at 10 Hz: the first sweep was lost when the bag started before the nodelet manager had
    # connected to /points (49 of 50).
    assert summary["sweeps_in"] == 50, summary
    assert summary["tracks_messages_out"] == 50, summary
    assert summary["distinct_confirmed_tracks"] >= 5, summary
    with open(out / "tracks.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows and {"stamp", "id", "label", "vx", "vy"} <= set(rows[0]), "tracks.csv has its columns"
