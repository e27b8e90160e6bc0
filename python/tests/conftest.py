"""Shared fixtures: short real runs of the agridem program into a temporary folder.

The program is $AGRIDEM_CLI (ctest sets it to the one it built) or build/apps/agridem.
"""
import os
import shutil
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# A short Charpy cut: the blade reaches the stalk at about 1.4 ms and has broken bonds by 2 ms.
# The scenario writes a time-series row every 10 us and a frame every 0.5 ms (its output keys).
CUT_DURATION_S = 0.002
CUT_SERIES_INTERVAL_S = 10e-6
CUT_FRAME_INTERVAL_S = 0.5e-3


def agridem_program():
    path = os.environ.get("AGRIDEM_CLI")
    if path:
        if not os.access(path, os.X_OK):
            pytest.fail(f"AGRIDEM_CLI={path}: not an executable program")
        return path
    path = os.path.join(REPO, "build", "apps", "agridem")
    if not os.access(path, os.X_OK):
        pytest.skip(f"no agridem program: build it (cmake --build build) or set AGRIDEM_CLI")
    return path


def run_agridem(scenario, folder, *options):
    command = [agridem_program(), "run", os.path.join(REPO, scenario), "-o", str(folder), "-q", "--threads", "1",
               *options]
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"{' '.join(command)}: exit code {done.returncode}\n{done.stderr}"
    return str(folder)


@pytest.fixture(scope="session")
def cut_folder(tmp_path_factory):
    return run_agridem("scenarios/charpy_cutting.yaml", tmp_path_factory.mktemp("runs") / "cut", "--duration",
                       str(CUT_DURATION_S))


@pytest.fixture(scope="session")
def bending_folder(tmp_path_factory):
    # 2000 steps of the bending test (5 ms): the tool has not reached the stalk yet.
    return run_agridem("scenarios/three_point_bending.yaml", tmp_path_factory.mktemp("runs") / "bend", "--steps",
                       "2000")


@pytest.fixture
def cut_copy(cut_folder, tmp_path):
    """A copy of the cut's result folder that a test may change."""
    copy = tmp_path / "cut_copy"
    shutil.copytree(cut_folder, copy)
    return copy
