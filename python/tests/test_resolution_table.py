"""tools/resolution_table.py: the convergence table from a sweep's folder (results.csv and the
cases' result folders), here a two-case folder made of one short real cut run."""
import csv
import json
import os
import shutil
import subprocess
import sys

from conftest import REPO


def make_sweep(cut_folder, root):
    os.makedirs(os.path.join(root, "cases"))
    rows = [{"case": 1, "specimen.sphere_radius [m]": 0.00257623, "specimen.layout_seed": 0, "status": "completed",
             "wall_time_s": 1.5},
            {"case": 2, "specimen.sphere_radius [m]": 0.00257623, "specimen.layout_seed": 1, "status": "completed",
             "wall_time_s": 2.5}]
    for r in rows:
        shutil.copytree(cut_folder, os.path.join(root, "cases", str(r["case"])))
    with open(os.path.join(root, "results.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return root


def test_cut_rows_phases_and_spread(cut_folder, tmp_path):
    root = make_sweep(cut_folder, str(tmp_path / "sweep"))
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "resolution_table.py"), root, "--markdown"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with open(os.path.join(cut_folder, "summary.json")) as fh:
        summary = json.load(fh)
    table = [line for line in done.stdout.splitlines() if line.startswith("| 2.58")]
    assert len(table) == 2, done.stdout
    cells = [c.strip() for c in table[0].strip("|").split("|")]
    # r, seed, particles, bonds, dt, steps, work, crossing, after, peak, peak crossing, broken, wall
    assert cells[1] == "0" and cells[2] == str(summary["particle_count"])
    assert abs(float(cells[6]) - summary["cutting_work_trapezoid_J"]) <= 0.005 * summary["cutting_work_trapezoid_J"]
    # The phases split the run: crossing + after = whole (each printed to 3 digits).
    assert abs(float(cells[7]) + float(cells[8]) - float(cells[6])) <= 0.01 * float(cells[6]) + 1e-3
    assert abs(float(cells[9]) - summary["peak_cutting_force_N"]) <= 0.005 * summary["peak_cutting_force_N"]
    assert cells[12] == "1.5"
    # Two identical layouts: no spread.
    assert "over 2 layouts, spread (max - min) 0.000 J" in done.stdout, done.stdout


def test_no_summary_is_reported_by_its_status(tmp_path):
    root = tmp_path / "sweep"
    os.makedirs(root / "cases" / "1")
    (root / "results.csv").write_text("case,specimen.sphere_radius [m],status,wall_time_s\n1,0.001,failed: x,\n")
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "resolution_table.py"), str(root)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "r = 1 mm: failed: x" in done.stdout, done.stdout
