# Shared fixtures of the Python tests (run by ctest as python_mjbench, with PYTHONPATH=build/python).
import pytest

import mjbench

POLICY_CAMERAS = ["front", "left_shoulder", "right_shoulder", "wrist"]


@pytest.fixture(autouse=True)
def no_mujoco_warnings():
    """Every test fails on a MuJoCo warning, as the C++ tests do."""
    before = mjbench.mujoco_warnings()
    yield
    assert mjbench.mujoco_warnings() == before, "MuJoCo printed a warning during the test"


@pytest.fixture(scope="session")
def env():
    return mjbench.Environment(cameras=POLICY_CAMERAS, image_size=128, headless=True)


@pytest.fixture(scope="session")
def close_jar(env):
    """One close_jar world for the whole run (compiling a scene takes about a second)."""
    return env.get_task("close_jar")
