"""Runs a bag through the pipeline: private ROS master, the launch file with use_sim_time, and
the lockstep player. Every process started here is stopped here, by its own pid."""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

SCRIPTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROS_PYTHON = "/usr/bin/python3"  # the one with rospy/rosbag (see docs/evaluation.md)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc, sig=signal.SIGINT, wait=10.0):
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, sig)  # its own session: roslaunch's children go with it
        proc.wait(timeout=wait)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=5)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            pass


def built_tool(name):
    """The path of this package's executable @p name in a sourced workspace (under
    CMAKE_PREFIX_PATH), or None. rosrun is ambiguous when other workspaces sit inside the package
    folder."""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        exe = os.path.join(prefix, "lib", "lidar_tracking", name)
        if prefix and os.access(exe, os.X_OK):
            return exe
    return None


def make_scenario_exe(caller):
    """The make_scenario executable (PATH first, then the sourced workspace); exits with a
    message naming @p caller when there is none."""
    exe = shutil.which("make_scenario") or built_tool("make_scenario")
    if exe:
        return exe
    sys.exit("%s: make_scenario not found: source the workspace (devel/setup.bash)" % caller)


class PipelineError(RuntimeError):
    """The pipeline could not be run: a bad launch argument, or a process that died."""


def check_launch_args(launch_args):
    """Raises PipelineError for an argument that is not name:=value or names a file that does
    not exist (params_file), before any process is started."""
    for arg in launch_args:
        name, sep, value = arg.partition(":=")
        if not sep or not name:
            raise PipelineError("launch argument %r is not name:=value" % arg)
        if name == "params_file" and value and not os.path.isfile(value):
            raise PipelineError("params_file %s does not exist (give an absolute path)" % value)


def _tail(path, n=15):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return ""


def run_pipeline(bag, out_dir, launch_args=(), timeout=10.0, log=sys.stderr):
    """-> (pipeline_output.bag path, player report dict). Raises PipelineError when the
    pipeline cannot start or dies while the bag plays (the player is stopped at once)."""
    check_launch_args(launch_args)
    port = free_port()
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:" + env.get("PATH", "")
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    env["ROS_LOG_DIR"] = os.path.join(out_dir, "ros_log")
    env.pop("ROS_IP", None)
    env["ROS_HOSTNAME"] = "127.0.0.1"
    out_bag = os.path.join(out_dir, "pipeline_output.bag")
    core = launch = None
    logs = []
    try:
        core_log = open(os.path.join(out_dir, "roscore.log"), "w")
        logs.append(core_log)
        core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=core_log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        deadline = time.monotonic() + 30
        while subprocess.call(["rosparam", "set", "/use_sim_time", "true"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL) != 0:
            if time.monotonic() > deadline or core.poll() is not None:
                raise PipelineError("ROS master on port %d did not start (see roscore.log)" % port)
            time.sleep(0.3)
        pl_log = open(os.path.join(out_dir, "pipeline.log"), "w")
        logs.append(pl_log)
        launch = subprocess.Popen(["roslaunch", "--wait", "lidar_tracking", "lidar_tracking.launch"] + list(launch_args),
                                  env=env, stdout=pl_log, stderr=subprocess.STDOUT, start_new_session=True)
        log.write("evaluate: pipeline started (master port %d), playing %s in lockstep\n" % (port, bag))
        cmd = [ROS_PYTHON, os.path.join(SCRIPTS, "lockstep_player.py"), bag, "--out", out_bag,
               "--timeout", str(timeout)]
        pl_path = os.path.join(out_dir, "pipeline.log")
        player = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=sys.stderr, text=True,
                                  start_new_session=True)
        reader = []  # the player's stdout, read while it runs (it may be long)
        t = threading.Thread(target=lambda: reader.append(player.stdout.read()), daemon=True)
        t.start()
        while player.poll() is None:
            if launch.poll() is not None:  # roslaunch exited: nothing will answer the player
                _stop(player, signal.SIGTERM, wait=5)
                raise PipelineError("the pipeline (roslaunch) exited with code %s while the bag played; "
                                    "last lines of %s:\n%s" % (launch.returncode, pl_path, _tail(pl_path)))
            time.sleep(0.2)
        t.join(timeout=10)
        stdout = reader[0] if reader else ""
        if player.returncode != 0 or not os.path.exists(out_bag):
            raise PipelineError("lockstep player failed (exit %d); last lines of %s:\n%s"
                                % (player.returncode, pl_path, _tail(pl_path)))
        report = json.loads(stdout.strip().splitlines()[-1])
        return out_bag, report
    finally:
        _stop(launch)
        _stop(core)
        for f in logs:
            f.close()
