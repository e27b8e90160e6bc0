#!/usr/bin/env python3
"""The convergence table of docs/validation.md from `agridem sweep` results over the sphere radius.

    /usr/bin/python3 tools/resolution_table.py RESULTS_DIR [RESULTS_DIR ...] [--markdown]

RESULTS_DIR is the -o folder of `agridem sweep studies/resolution_<test>_sweep.yaml` (or any
sweep that varies specimen.sphere_radius, and perhaps specimen.layout_seed: then the crossing's
mean and spread over the layouts at each radius too): its results.csv and cases/<n>/ folders.
One row per case: the radius (and layout seed), the particle and bond counts, the run's time step and wall time, and by test
  cut:         cutting work by the study's method (trapezoid rule on the cutting-force curve,
               x 3.47 m/s) over the run, while the blade edge crosses the stalk (edge x <= D/2)
               and after (the phases of tools/validation_stats.py cut), the peak force, the
               peak while crossing, bonds broken;
  bending:     peak force and the tool travel at the peak;
  compression: force at 30 % and at 75 % deflection, and the largest force up to 30 % with the
               deflection where it is reached (the bark ring's peak before it gives way: the
               study's curve has a plateau there), from the case's *_curve.csv.
The test is read from each case's summary.json (the figures it has). --edge and --diameter as
in tools/validation_stats.py. Given two or more cut sweeps over layout seeds (one per blade), it
also compares every pair at each radius both ran: the difference of the crossing's means against
the larger of the two spreads (max - min over the layouts) and the larger standard deviation;
"apart" when the difference exceeds three spreads (the criterion of docs/validation.md §4).
Needs Debian's python3-h5py and python3-numpy.
"""

import argparse
import csv
import glob
import json
import os
import sys

# A python3 without these modules starts the script again under Debian's, or says what to install.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from agridem._modules import run_with_modules  # noqa: E402  (standard library only)

run_with_modules(("h5py", "numpy"), __file__, sys.argv[1:])

import h5py  # noqa: E402
import numpy as np  # noqa: E402

STUDY_SPEED = 3.47  # m/s, the study's impact speed (model.md §7)
RADIUS_COLUMN = "specimen.sphere_radius [m]"
SEED_COLUMN = "specimen.layout_seed"


def rotate(q, v):
    w, u = q[0], np.asarray(q[1:])
    return v + 2 * np.cross(u, np.cross(u, v) + w * v)


def cut_phases(case_dir, edge, half):
    """(whole, crossing, after) work in J and the peak force while crossing in N, or None."""
    curves = sorted(glob.glob(os.path.join(case_dir, "*_curve.csv")))
    h5s = sorted(glob.glob(os.path.join(case_dir, "*.h5")))
    if not curves or not h5s:
        return None
    a = np.loadtxt(curves[0], delimiter=",", skiprows=1, ndmin=2)
    t, f = a[:, 0], a[:, 1]
    with h5py.File(h5s[0], "r") as h:
        if "/series/bodies/arm/orientation" not in h:
            return None
        st = h["/series/time"][()]
        q = h["/series/bodies/arm/orientation"][()]
        p = h["/series/bodies/arm/position"][()]
    ex = np.array([p[k][0] + rotate(q[k], edge)[0] for k in range(len(st))])
    crossing = np.interp(t, st, ex) <= half

    def work(mask):
        return float(np.trapz(f[mask], t[mask]) * STUDY_SPEED) if mask.sum() > 1 else 0.0

    peak_crossing = float(np.max(np.where(crossing, f, -np.inf))) if crossing.any() else float("nan")
    return work(t >= 0), work(crossing), work(~crossing), peak_crossing


def compression_peak(case_dir, up_to_pct):
    """(largest force in N, its deflection in %) of the compression curve up to up_to_pct, or None."""
    curves = sorted(glob.glob(os.path.join(case_dir, "*_curve.csv")))
    if not curves:
        return None
    a = np.loadtxt(curves[0], delimiter=",", skiprows=1, ndmin=2)  # deflection_pct, force_N, ...
    upto = a[a[:, 0] <= up_to_pct]
    if len(upto) == 0:
        return None
    k = int(np.argmax(upto[:, 1]))
    return float(upto[k, 1]), float(upto[k, 0])


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{digits}g}" if abs(v) < 1e3 else f"{v:.0f}"


def rows_of(results_dir, edge, half):
    with open(os.path.join(results_dir, "results.csv"), newline="") as fh:
        table = list(csv.DictReader(fh))
    width = len(str(len(table)))
    out = []
    for row in table:
        case_dir = os.path.join(results_dir, "cases", str(row["case"]).zfill(width))
        path = os.path.join(case_dir, "summary.json")
        if not os.path.exists(path):
            out.append({"r_mm": float(row[RADIUS_COLUMN]) * 1e3, "status": row.get("status", "no summary")})
            continue
        with open(path) as fh:
            s = json.load(fh)
        r = {"r_mm": float(row[RADIUS_COLUMN]) * 1e3, "seed": int(row[SEED_COLUMN]) if SEED_COLUMN in row else None,
             "status": s.get("status"), "particles": s.get("particle_count"),
             "bonds": s.get("bond_count"), "dt_us": s.get("time_step_s", float("nan")) * 1e6, "steps": s.get("steps"),
             "wall_s": float(row.get("wall_time_s") or s.get("wall_time_s") or "nan"), "broken": s.get("bonds_broken")}
        if "cutting_work_trapezoid_J" in s:
            r["kind"] = "cut"
            r["work_J"] = s["cutting_work_trapezoid_J"]
            r["peak_N"] = s.get("peak_cutting_force_N")
            phases = cut_phases(case_dir, edge, half)
            if phases:
                r["crossing_J"], r["after_J"], r["peak_crossing_N"] = phases[1], phases[2], phases[3]
        elif "displacement_at_peak_m" in s:
            r["kind"] = "bending"
            r["peak_N"] = s.get("peak_force_N")
            r["at_peak_mm"] = (s.get("displacement_at_peak_m") or float("nan")) * 1e3
        elif "force_at_30pct_N" in s:
            r["kind"] = "compression"
            r["f30_N"] = s.get("force_at_30pct_N")
            r["f75_N"] = s.get("force_at_75pct_N")
            peak = compression_peak(case_dir, 30.0)
            if peak:
                r["peak30_N"], r["peak30_pct"] = peak
        out.append(r)
    return out


COLUMNS = {
    "cut": [("work_J", "cut work (J)"), ("crossing_J", "crossing (J)"), ("after_J", "after (J)"),
            ("peak_N", "peak (N)"), ("peak_crossing_N", "peak crossing (N)"), ("broken", "bonds broken")],
    "bending": [("peak_N", "peak (N)"), ("at_peak_mm", "at peak (mm)"), ("broken", "bonds broken")],
    "compression": [("f30_N", "F at 30 % (N)"), ("f75_N", "F at 75 % (N)"), ("peak30_N", "peak to 30 % (N)"),
                    ("peak30_pct", "at (%)"), ("broken", "bonds broken")],
}
COMMON = [("r_mm", "r (mm)"), ("particles", "particles"), ("bonds", "bonds"), ("dt_us", "dt (us)"), ("steps", "steps")]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", help="sweep result folders")
    ap.add_argument("--edge", default="0,0,-815", help="cut: the blade edge in the arm's frame, mm (x,y,z)")
    ap.add_argument("--diameter", type=float, default=24.8, help="cut: the stalk's diameter, mm")
    ap.add_argument("--markdown", action="store_true", help="a Markdown table")
    a = ap.parse_args()
    edge = np.array([float(v) for v in a.edge.split(",")]) * 1e-3
    layouts = {}  # sweep folder name -> {radius (mm): [crossing work (J) of each layout]}, cut sweeps over seeds
    for d in a.dirs:
        rows = rows_of(d, edge, 0.5 * a.diameter * 1e-3)
        kind = next((r["kind"] for r in rows if "kind" in r), None)
        seeds = any(r.get("seed") is not None for r in rows)
        cols = COMMON[:1] + ([("seed", "layout seed")] if seeds else []) + COMMON[1:] + COLUMNS.get(kind, []) + [("wall_s", "wall time (s)")]
        print(f"{os.path.basename(os.path.normpath(d))} ({kind or 'no results'})")
        cells = [[h for _, h in cols]] + [[r.get("status", "") if k == "status" else fmt(r.get(k)) for k, _ in cols] for r in rows]
        if a.markdown:
            for i, c in enumerate(cells):
                print("| " + " | ".join(c) + " |")
                if i == 0:
                    print("|" + "---|" * len(c))
        else:
            w = [max(len(c[i]) for c in cells) for i in range(len(cols))]
            for c in cells:
                print("  ".join(v.rjust(w[i]) for i, v in enumerate(c)))
        if seeds and kind == "cut":
            # The spread of layouts at each radius: mean and (max - min) of the crossing's work.
            name = os.path.basename(os.path.normpath(d))
            layouts[name] = {}
            for radius in sorted({r["r_mm"] for r in rows}, reverse=True):
                w = [r["crossing_J"] for r in rows if r["r_mm"] == radius and "crossing_J" in r]
                if w:
                    layouts[name][radius] = w
                    wall = [r["wall_s"] for r in rows if r["r_mm"] == radius and "crossing_J" in r]
                    print(f"  r = {radius:.3g} mm: crossing {np.mean(w):.3f} J over {len(w)} layouts "
                          f"({min(w):.3f} - {max(w):.3f} J), spread (max - min) {max(w) - min(w):.3f} J, "
                          f"standard deviation {np.std(w, ddof=1) if len(w) > 1 else 0:.3f} J; "
                          f"wall time {np.mean(wall):.3g} s a case on average")
        for r in rows:
            if not str(r.get("status", "")).startswith("completed"):
                print(f"  r = {r['r_mm']:.5g} mm: {r.get('status')}")
    if len(layouts) > 1:
        compare_blades(layouts, a.markdown)


def ratio(a, b, digits):
    """a / b, or 0 for two equal results (a = b = 0), or inf for a difference with no spread."""
    return f"{a / b:.{digits}f}" if b > 0 else ("0" if a == 0 else "inf")


def compare_blades(layouts, markdown):
    """Every pair of seeded cut sweeps at each radius both have (two layouts at least each): the
    difference of the crossing's mean work against the larger spread and standard deviation."""
    head = ["r (mm)", "blades", "means (J)", "difference (J)", "larger spread (J)", "in spreads",
            "larger std. dev. (J)", "in std. devs", "apart (> 3 spreads)"]
    cells = [head]
    names = list(layouts)
    # The folders' common start left out (resolution_seeds_wedge, ..._serrated: wedge, serrated).
    common = os.path.commonprefix(names)
    common = common[:common.rfind("_") + 1]  # up to a whole word: wedge and wedge20 stay apart
    short = {n: n[len(common):] or n for n in names}
    radii = sorted({r for w in layouts.values() for r in w}, reverse=True)
    for radius in radii:
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                wa, wb = layouts[names[i]].get(radius), layouts[names[j]].get(radius)
                if not wa or not wb or len(wa) < 2 or len(wb) < 2:
                    continue
                diff = abs(np.mean(wa) - np.mean(wb))
                spread = max(max(wa) - min(wa), max(wb) - min(wb))
                sd = max(np.std(wa, ddof=1), np.std(wb, ddof=1))
                cells.append([fmt(radius), f"{short[names[i]]} - {short[names[j]]}", f"{np.mean(wa):.3f}, {np.mean(wb):.3f}",
                              f"{diff:.3f}", f"{spread:.3f}", ratio(diff, spread, 2), f"{sd:.3f}", ratio(diff, sd, 1),
                              "yes" if diff > 3 * spread else "no"])
    print("the blades' crossing work, pair by pair")
    if markdown:
        for k, c in enumerate(cells):
            print("| " + " | ".join(c) + " |")
            if k == 0:
                print("|" + "---|" * len(c))
    else:
        w = [max(len(c[k]) for c in cells) for k in range(len(head))]
        for c in cells:
            print("  ".join(v.rjust(w[k]) for k, v in enumerate(c)))


if __name__ == "__main__":
    main()
