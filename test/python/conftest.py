"""Makes scripts/ importable (the evaluation package lives there), and finds the built tools."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))

from lidar_tracking_eval.runner import built_tool  # noqa: E402


@pytest.fixture
def make_scenario_exe():
    """The built make_scenario of the sourced workspace; the test is skipped without one."""
    exe = built_tool("make_scenario")
    if not exe:
        pytest.skip("make_scenario is not built in a sourced workspace (run through make test)")
    return exe
