"""make_scenario's command line: bad arguments give a clear message, exit code 2 and no bag
(not even a partial one); a good call writes exactly the requested bag."""
import subprocess

import pytest


@pytest.fixture
def run(make_scenario_exe):
    """make_scenario with these arguments -> CompletedProcess (text output)."""
    def call(args):
        return subprocess.run([make_scenario_exe] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              timeout=120)
    return call


@pytest.mark.parametrize("args, message", [
    (["--preset", "moon_base", "--duration", "1"], "moon_base"),
    (["--duration", "-3"], "duration"),
    (["--duration", "0"], "duration"),
    (["--seed", "abc", "--duration", "1"], "seed"),
    (["--no-such-flag", "--duration", "1"], "no-such-flag"),
])
def test_bad_arguments_exit_2_without_a_bag(tmp_path, run, args, message):
    out = tmp_path / "x.bag"
    p = run(args + ["--out", str(out)])
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert list(tmp_path.iterdir()) == [], "nothing may be left behind"


def test_unwritable_path_exit_2(tmp_path, run):
    p = run(["--duration", "1", "--out", str(tmp_path / "missing_dir" / "x.bag")])
    assert p.returncode == 2, p.stderr
    assert not (tmp_path / "missing_dir").exists()


def test_missing_out_exit_2(run):
    p = run(["--duration", "1"])
    assert p.returncode == 2
    assert "--out" in p.stderr


def test_good_call_writes_only_the_bag(tmp_path, run):
    out = tmp_path / "short.bag"
    p = run(["--preset", "multi_lane", "--seed", "2", "--duration", "0.3", "--no-camera", "--out", str(out)])
    assert p.returncode == 0, p.stderr
    assert [f.name for f in tmp_path.iterdir()] == ["short.bag"]
    assert out.stat().st_size > 100000
