"""Shared set-up of the Python tests (run by ctest, label "python": tests/python/python_tests.cmake).

The tests compare the package with the gnssray command, the independent truth: the command is
given by GNSSRAY_CLI, and the demo map (synth corridor, voxelize) is made once by the ctest
fixture python_demo_map into GNSSRAY_PY_WORK. Run by hand:
  GNSSRAY_CLI=build/bin/gnssray GNSSRAY_PY_WORK=/tmp/w PYTHONPATH=build/python \\
    /opt/gnssray-venv/bin/python -m pytest tests/python
"""
import os
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PLAN = os.path.join(REPO, "data", "demo_corridor_plan.csv")
# The demo of scripts/demo.sh at the fixed window of tests/regression.
START, END, STEP = "2026-01-01T12:00:00Z", "2026-01-01T14:00:00Z", "10min"


def cli_path():
    exe = os.environ.get("GNSSRAY_CLI")
    if not exe or not os.path.exists(exe):
        pytest.skip("GNSSRAY_CLI (the gnssray command) is not set or does not exist")
    return exe


def run_cli(*args):
    r = subprocess.run([cli_path(), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, f"gnssray {' '.join(args)} exited {r.returncode}: {r.stderr}"
    return r.stdout


def make_demo_map(work):
    """synth corridor + voxelize into `work` (once); returns the map's path."""
    gvx = os.path.join(work, "corridor.gvx")
    if not os.path.exists(gvx):
        os.makedirs(work, exist_ok=True)
        run_cli("synth", "corridor", "-o", os.path.join(work, "corridor.las"))
        run_cli("voxelize", os.path.join(work, "corridor.las"), "-o", gvx + ".part.gvx", "--quiet")
        os.replace(gvx + ".part.gvx", gvx)
    return gvx


@pytest.fixture(scope="session")
def work():
    w = os.environ.get("GNSSRAY_PY_WORK")
    if not w:
        pytest.skip("GNSSRAY_PY_WORK (the tests' work folder) is not set")
    os.makedirs(w, exist_ok=True)
    return w


@pytest.fixture(scope="session")
def demo_map_path(work):
    return make_demo_map(work)


@pytest.fixture(scope="session")
def gnssray_module():
    try:
        import gnssray
    except ImportError as e:
        pytest.skip(f"the gnssray module cannot be imported: {e}")
    return gnssray
