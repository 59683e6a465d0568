"""Runs a bag through the pipeline: private ROS master, the launch file with use_sim_time, and
the lockstep player. Every process started here is stopped here, by its own pid."""
import json
import os
import signal
import socket
import subprocess
import sys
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


def run_pipeline(bag, out_dir, launch_args=(), timeout=10.0, log=sys.stderr):
    """-> (pipeline_output.bag path, player report dict)."""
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
                raise RuntimeError("ROS master on port %d did not start (see roscore.log)" % port)
            time.sleep(0.3)
        pl_log = open(os.path.join(out_dir, "pipeline.log"), "w")
        logs.append(pl_log)
        launch = subprocess.Popen(["roslaunch", "--wait", "lidar_tracking", "lidar_tracking.launch"] + list(launch_args),
                                  env=env, stdout=pl_log, stderr=subprocess.STDOUT, start_new_session=True)
        log.write("evaluate: pipeline started (master port %d), playing %s in lockstep\n" % (port, bag))
        cmd = [ROS_PYTHON, os.path.join(SCRIPTS, "lockstep_player.py"), bag, "--out", out_bag,
               "--timeout", str(timeout)]
        player = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=sys.stderr, text=True)
        if player.returncode != 0 or not os.path.exists(out_bag):
            raise RuntimeError("lockstep player failed (exit %d); pipeline log: %s"
                               % (player.returncode, os.path.join(out_dir, "pipeline.log")))
        report = json.loads(player.stdout.strip().splitlines()[-1])
        return out_bag, report
    finally:
        _stop(launch)
        _stop(core)
        for f in logs:
            f.close()
