"""The plot helpers and tools/plot_results.py write PNG files; the energy plot puts the
particle-side terms on an axis of their own."""
import os
import subprocess
import sys

import pytest

import agridem
import agridem.plots
from conftest import REPO

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def assert_png(path):
    assert os.path.getsize(path) > 1000, path
    with open(path, "rb") as f:
        assert f.read(8) == PNG_SIGNATURE, path


@pytest.fixture(scope="module")
def cut(cut_folder):
    with agridem.load(cut_folder) as result:
        yield result


def test_save_all_writes_every_plot(cut, tmp_path):
    written = agridem.plots.save_all(cut, tmp_path)
    names = [os.path.basename(p) for p in written]
    assert names == [f"charpy_cutting_{k}.png" for k in ("curve", "energy", "bonds", "frame")]
    for path in written:
        assert_png(path)


def test_energy_plot_separates_particle_and_body_terms(cut):
    figure = agridem.plots.energy(cut)
    bodies, particles, residual = figure.axes
    body_labels = {line.get_label() for line in bodies.get_lines()}
    particle_labels = {line.get_label() for line in particles.get_lines()}
    assert body_labels and body_labels <= set(agridem.BODY_TERMS)
    assert particle_labels and particle_labels <= set(agridem.PARTICLE_TERMS)
    assert "work_by_walls" in particle_labels and "body_kinetic" in body_labels
    # The flywheel's ~200 J on the first axis, the cut's fraction of a joule on the second, so
    # that the particle-side terms do not lie on zero.
    low, high = particles.get_ylim()
    assert high - low < 1.0
    low, high = bodies.get_ylim()
    assert high > 100.0
    assert len(residual.get_lines()) == 1


def test_frame_view_of_a_plane(cut):
    ax = agridem.plots.frame(cut, 2, plane="xz")
    assert ax.get_xlabel() == "x (mm)" and ax.get_ylabel() == "z (mm)"
    assert "frame 2 of 5" in ax.get_title()
    # The view is the stalk (about 25 mm wide, 121 mm long) and a margin, not the 0.9 m arm.
    low, high = ax.get_ylim()
    assert 120 < high - low < 300
    with pytest.raises(ValueError, match="two different axes"):
        agridem.plots.frame(cut, 0, plane="xx")


def test_plot_results_script(cut_folder, tmp_path):
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "plot_results.py"), cut_folder, "-o",
                           str(tmp_path), "--frame", "1"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    printed = done.stdout.split()
    assert [os.path.basename(p) for p in printed] == [f"charpy_cutting_{k}.png" for k in ("curve", "energy",
                                                                                        "bonds", "frame")]
    for path in printed:
        assert_png(path)


def test_plot_results_script_on_a_folder_that_is_no_result(tmp_path):
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "plot_results.py"), str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "not an agridem result" in done.stderr
