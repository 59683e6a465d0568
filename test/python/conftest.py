"""Makes scripts/ importable (the evaluation package lives there), and finds the built tools."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))


@pytest.fixture
def make_scenario_exe():
    """The built make_scenario of the sourced workspace (rosrun is ambiguous when other
    workspaces sit inside the package folder); the test is skipped without one."""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        exe = os.path.join(prefix, "lib", "lidar_tracking", "make_scenario")
        if prefix and os.access(exe, os.X_OK):
            return exe
    pytest.skip("make_scenario is not built in a sourced workspace (run through make test)")
