"""What load() says about paths that are not a whole result, and about missing modules."""
import os
import subprocess
import sys
import warnings

import h5py
import pytest

import agridem
import agridem.plots
from agridem import _modules
from conftest import REPO, run_agridem


def test_missing_path(tmp_path):
    with pytest.raises(agridem.ResultError, match="no such file or folder"):
        agridem.load(tmp_path / "nothing")


def test_folder_without_result(tmp_path):
    (tmp_path / "notes.txt").write_text("not a result")
    with pytest.raises(agridem.ResultError, match=r"not an agridem result: no \.h5 file"):
        agridem.load(tmp_path)


def test_folder_with_only_a_temporary_file(tmp_path):
    (tmp_path / "x.h5.tmp").write_bytes(b"")
    with pytest.raises(agridem.ResultError, match="setting up its result file here, or was killed"):
        agridem.load(tmp_path)


def test_hdf5_file_of_another_program(tmp_path):
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["data"] = [1.0, 2.0]
    with pytest.raises(agridem.ResultError, match="not an agridem result file"):
        agridem.load(tmp_path)


def test_file_that_does_not_open(tmp_path):
    (tmp_path / "broken.h5").write_bytes(b"not HDF5 at all")
    with pytest.raises(agridem.ResultError, match="HDF5 cannot open it"):
        agridem.load(tmp_path / "broken.h5")


def make_running(folder):
    """The folder as a killed run leaves it: no summary.json, no CSV, status 'running'."""
    os.remove(os.path.join(folder, "summary.json"))
    os.remove(os.path.join(folder, "charpy_cutting_curve.csv"))
    with h5py.File(os.path.join(folder, "charpy_cutting.h5"), "r+") as f:
        f.attrs["status"] = "running"


def test_run_that_died_loads_with_a_warning(cut_copy):
    make_running(cut_copy)
    with pytest.warns(agridem.IncompleteResultWarning, match="did not finish .*201 time-series rows .*5 frames"):
        result = agridem.load(cut_copy)
    with result:
        assert not result.complete and result.running
        assert result.status == "running" and result.summary == {}
        assert result.curve is None and "cutting_force_N" not in result.series
        assert len(result.series) == 201 and len(result.frames) == 5
        assert result.frames[-1].position.shape == (295, 3)


def test_run_still_going_names_its_pid(cut_copy):
    make_running(cut_copy)
    # A lock file of a live process (this one), as agridem run holds it while it writes.
    (cut_copy / ".agridem.lock").write_text(f"{os.getpid()}\n")
    with pytest.warns(agridem.IncompleteResultWarning, match=f"the run \\(pid {os.getpid()}\\) is still writing"):
        agridem.load(cut_copy).close()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        agridem.load(cut_copy, warn=False).close()  # warn=False: no warning, the state is in .complete


def test_missing_module_names_the_debian_package():
    # A python3 where pandas cannot be imported: sys.modules[name] = None makes `import` fail.
    code = ("import sys; sys.modules['pandas'] = None\n"
            "import agridem\n"
            "try:\n    agridem.load('.')\n"
            "except agridem.MissingModuleError as e:\n    print(e)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": os.path.join(REPO, "python")})
    assert done.returncode == 0, done.stderr
    assert "needs the Python module 'pandas'" in done.stdout
    assert "apt-get install python3-pandas" in done.stdout


def test_script_start_names_missing_modules(monkeypatch, capsys):
    monkeypatch.setenv("AGRIDEM_PYTHON_SWITCHED", "1")  # no second start under another python3
    with pytest.raises(SystemExit) as stop:
        _modules.run_with_modules(("numpy", "agridem_no_such_module"), "tools/some_script.py", [])
    message = str(stop.value.code)
    assert message.startswith("some_script.py: ")
    assert "cannot import agridem_no_such_module:" in message and "numpy" not in message.split(":")[1]
    assert "apt-get install python3-agridem_no_such_module" in message
    _modules.run_with_modules(("numpy", "h5py"), "tools/some_script.py", [])  # all there: returns


def test_result_without_particle_and_bond_states(tmp_path):
    # The demo with output.particles and output.bonds off: frames hold the meshes only.
    scenario = tmp_path / "no_states.yaml"
    scenario.write_text(f"name: no_states\ninclude: {os.path.join(REPO, 'scenarios', 'demo_settle.yaml')}\n"
                        "solver: {duration: 0.01 s}\noutput: {interval: 5 ms, particles: false, bonds: false}\n")
    with agridem.load(run_agridem(str(scenario), tmp_path / "out")) as result:
        assert len(result.frames) == 3 and len(result.particles) == 288
        with pytest.raises(agridem.ResultError, match="no particle states in its frames"):
            result.frames[-1].position
        with pytest.raises(agridem.ResultError, match="no bond states in its frames"):
            result.frames[-1].bond_intact
        assert result.frames[-1].body_vertices("tray").shape == result.bodies["tray"].vertices.shape
        assert len(agridem.plots.frame(result).collections) == 1  # the tray's triangles alone
