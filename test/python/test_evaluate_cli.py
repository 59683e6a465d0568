"""evaluate.py's command line: a launch argument it cannot use, or a pipeline that dies, is a
clear message and exit code 2, at once (not a traceback after the player's 60 s start-up wait)."""
import os
import subprocess
import sys

import pytest

from lidar_tracking_eval.runner import PipelineError, check_launch_args

EVALUATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "evaluate.py")


def evaluate(args, timeout=120):
    return subprocess.run([sys.executable, EVALUATE] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("arg, message", [
    ("params_file:=/no/such/params.yaml", "does not exist"),
    ("params_file", "name:=value"),
    (":=3", "name:=value"),
])
def test_bad_launch_arguments_are_refused_before_anything_starts(tmp_path, arg, message):
    with pytest.raises(PipelineError, match=message):
        check_launch_args([arg])
    bag = tmp_path / "x.bag"
    bag.write_bytes(b"")  # never opened: the arguments are checked first
    p = evaluate(["--bag", str(bag), "--out", str(tmp_path / "eval"), "--launch-arg", arg])
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "eval" / "roscore.log").exists(), "no ROS master may have been started"


def test_good_launch_arguments_pass(tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("tracker/confirm_hits: 6\n")
    check_launch_args(["params_file:=%s" % params, "fixed_frame:=odom", "params_file:="])


def test_a_pipeline_that_cannot_start_fails_fast(tmp_path, make_scenario_exe):
    # A params file that exists but is no YAML: roslaunch exits at once. The player used to wait
    # 60 s for a subscriber and end in a traceback.
    bag = tmp_path / "s.bag"
    subprocess.check_call([make_scenario_exe, "--preset", "urban_intersection", "--duration", "0.3", "--no-camera",
                           "--out", str(bag)], stdout=subprocess.DEVNULL)
    params = tmp_path / "broken.yaml"
    params.write_text("tracker/confirm_hits: [unclosed\n")
    p = evaluate(["--bag", str(bag), "--out", str(tmp_path / "eval"), "--launch-arg", "params_file:=%s" % params])
    assert p.returncode == 2, p.stderr
    # The runner saw roslaunch exit (it stops the player then), not the player's start-up timeout.
    assert "(roslaunch) exited" in p.stderr and "nobody subscribes" not in p.stderr, p.stderr
    assert "Traceback" not in p.stderr, p.stderr
