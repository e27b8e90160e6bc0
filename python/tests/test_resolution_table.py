"""tools/resolution_table.py: the convergence table from a sweep's folder (results.csv and the
cases' result folders), here a two-case folder made of one short real cut run."""
import csv
import glob
import json
import os
import shutil
import subprocess
import sys

from conftest import REPO


def scale_force(case_dir, factor):
    """Multiply the cutting-force curve of a copied case by factor: every phase's work scales with it."""
    (curve,) = glob.glob(os.path.join(case_dir, "*_curve.csv"))
    with open(curve) as fh:
        lines = fh.read().splitlines()
    out = [lines[0]]
    for line in lines[1:]:
        t, f = line.split(",")[:2]
        out.append(f"{t},{float(f) * factor!r}")
    with open(curve, "w") as fh:
        fh.write("\n".join(out) + "\n")


def make_sweep(cut_folder, root, factors=(1.0, 1.0)):
    """Two layouts of one radius, each the short cut with its force scaled by its factor."""
    os.makedirs(os.path.join(root, "cases"))
    rows = [{"case": 1, "specimen.sphere_radius [m]": 0.00257623, "specimen.layout_seed": 0, "status": "completed",
             "wall_time_s": 1.5},
            {"case": 2, "specimen.sphere_radius [m]": 0.00257623, "specimen.layout_seed": 1, "status": "completed",
             "wall_time_s": 2.5}]
    for r, factor in zip(rows, factors):
        shutil.copytree(cut_folder, os.path.join(root, "cases", str(r["case"])))
        if factor != 1.0:
            scale_force(os.path.join(root, "cases", str(r["case"])), factor)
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
    assert "spread (max - min) 0.000 J" in done.stdout, done.stdout
    assert "wall time 2 s a case on average" in done.stdout, done.stdout


def test_two_blades_compared_in_spreads_of_layouts(cut_folder, tmp_path):
    # Blade a: layouts of 1.0 and 1.1 x the short cut's crossing work C; blade b: 2.0 and 2.1 x C.
    # The means differ by 1.0 C, each spread is 0.1 C: 10 spreads apart. Blade c: 1.0 and 1.5 x C,
    # a mean 0.2 C from a's against a spread of 0.5 C: 0.4 spreads, not apart.
    a = make_sweep(cut_folder, str(tmp_path / "seeds_a"), (1.0, 1.1))
    b = make_sweep(cut_folder, str(tmp_path / "seeds_b"), (2.0, 2.1))
    c = make_sweep(cut_folder, str(tmp_path / "seeds_c"), (1.0, 1.5))
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "resolution_table.py"), a, b, c, "--markdown"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    pairs = {cells[1]: cells for cells in ([x.strip() for x in line.strip("|").split("|")]
                                           for line in done.stdout.splitlines() if " - " in line and line.startswith("|"))}
    assert set(pairs) == {"a - b", "a - c", "b - c"}, done.stdout
    # r, blades, means, difference, larger spread, in spreads, larger std. dev., in std. devs, apart
    assert pairs["a - b"][5] == "10.00" and pairs["a - b"][8] == "yes", pairs["a - b"]
    assert pairs["a - c"][5] == "0.40" and pairs["a - c"][8] == "no", pairs["a - c"]
    # b - c: means 2.05 C and 1.25 C, the larger spread 0.5 C: 1.6 spreads.
    assert pairs["b - c"][5] == "1.60" and pairs["b - c"][8] == "no", pairs["b - c"]


def test_no_summary_is_reported_by_its_status(tmp_path):
    root = tmp_path / "sweep"
    os.makedirs(root / "cases" / "1")
    (root / "results.csv").write_text("case,specimen.sphere_radius [m],status,wall_time_s\n1,0.001,failed: x,\n")
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "resolution_table.py"), str(root)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "r = 1 mm: failed: x" in done.stdout, done.stdout


def test_compression_rows_with_the_peak_up_to_thirty_percent(tmp_path):
    # A made-up compression case: the force rises to 120 N at 10 %, falls to 5 N at 30 % and
    # rises again to 400 N at 75 %; the peak up to 30 % is the 120 N at 10 %, not the 400 N.
    root = tmp_path / "sweep"
    case = root / "cases" / "1"
    os.makedirs(case)
    curve = [(0.0, 0.0), (10.0, 120.0), (20.0, 30.0), (30.0, 5.0), (50.0, 200.0), (75.0, 400.0)]
    (case / "side_compression_curve.csv").write_text(
        "deflection_pct,force_N,displacement_m\n" + "".join(f"{d},{f},{d * 1e-4}\n" for d, f in curve))
    (case / "summary.json").write_text(json.dumps({
        "status": "completed", "particle_count": 10, "bond_count": 20, "time_step_s": 1e-6, "steps": 100,
        "bonds_broken": 3, "force_at_30pct_N": 5.0, "force_at_75pct_N": 400.0}))
    (root / "results.csv").write_text("case,specimen.sphere_radius [m],status,wall_time_s\n1,0.001,completed,4\n")
    done = subprocess.run([sys.executable, os.path.join(REPO, "tools", "resolution_table.py"), str(root), "--markdown"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    (row,) = [line for line in done.stdout.splitlines() if line.startswith("| 1 |")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    # r, particles, bonds, dt, steps, F at 30 %, F at 75 %, peak to 30 %, at (%), broken, wall
    assert cells[5:11] == ["5", "400", "120", "10", "3", "4"], cells
