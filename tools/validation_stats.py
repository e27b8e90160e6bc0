#!/usr/bin/env python3
"""Figures of docs/validation.md from agridem result folders (one run per folder).

    python3 tools/validation_stats.py cut RESULT_DIR [RESULT_DIR ...]
    python3 tools/validation_stats.py bonds RESULT_DIR [--axis x|z]
    python3 tools/validation_stats.py bending RESULT_DIR
    python3 tools/validation_stats.py compression RESULT_DIR

cut:         cutting work by the study's method (trapezoid rule on the main curve, x 3.47 m/s)
             over the whole run, while the blade edge crosses the stalk (edge x <= D/2) and
             after; the peak force and its time; the edge's track. The edge is the arm-frame
             point --edge (mm, default 0,0,-815: meshes/README.md), D is --diameter (24.8 mm).
bonds:       bonds by type: count, broken by mode (last frame), how many of the broken ones lie
             within 6 mm of the cut plane / mid-span (bond midpoint at t = 0 along --axis),
             break times; the energy ledger at the end.
bending:     force at tool travels, peak, slope of the rising section, the plastic section.
compression: force at deflections, the fit of ln F over 30-75 %, spheres outside the jaws.
details:     the other figures of docs/validation.md: the bonds across the plane z = 0 (or x = 0
             with --axis x) by type and how many are intact at the end; spheres caught under
             the fixing unit (centres at x > 2.54 mm, 2.5 < z < 6 mm) every 2 ms; the main
             curve's longest stretch below 0.5 N and its mean over --range; the particles
             that fell more than 0.1 m below the lowest start position, their lowest z and
             largest speed at the last frame.

Needs Debian's python3-h5py and python3-numpy (layout: docs/output.md).
"""
import argparse
import glob
import os
import sys
from collections import Counter

# A python3 without these modules starts the script again under Debian's, or says what to install.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from agridem._modules import run_with_modules  # noqa: E402  (standard library only)

run_with_modules(("h5py", "numpy"), __file__, sys.argv[1:])

import h5py  # noqa: E402
import numpy as np  # noqa: E402

STUDY_SPEED = 3.47  # m/s, the study's impact speed (model.md §7)
MODES = {1: "tension", 2: "compression", 3: "shear"}


def h5_of(d):
    # The result, not the state for agridem resume (checkpoint.h5, docs/output.md).
    names = sorted(f for f in glob.glob(os.path.join(d, "*.h5")) if os.path.basename(f) != "checkpoint.h5")
    return h5py.File(names[0], "r")


def curve_of(d):
    return np.loadtxt(sorted(glob.glob(os.path.join(d, "*_curve.csv")))[0], delimiter=",", skiprows=1, ndmin=2)


def rotate(q, v):
    w, u = q[0], np.asarray(q[1:])
    return v + 2 * np.cross(u, np.cross(u, v) + w * v)


def edge_track(h, edge):
    """Times and rig-frame positions (m) of the arm-frame point `edge` (m), or None."""
    if "/series/bodies/arm/orientation" not in h:
        return None
    st = h["/series/time"][()]
    q = h["/series/bodies/arm/orientation"][()]
    p = h["/series/bodies/arm/position"][()]
    return st, np.array([p[k] + rotate(q[k], edge) for k in range(len(st))])


def cut(dirs, edge_mm, diameter_mm):
    edge = np.asarray(edge_mm, dtype=float) * 1e-3
    half = 0.5 * diameter_mm * 1e-3
    for d in dirs:
        a = curve_of(d)
        t, f = a[:, 0], a[:, 1]

        def work(mask):
            return np.trapz(f[mask], t[mask]) * STUDY_SPEED if mask.sum() > 1 else 0.0

        i = int(np.argmax(f))
        name = os.path.basename(os.path.normpath(d))
        h = h5_of(d)
        track = edge_track(h, edge)
        if track is None:
            print(f"{name}: trapezoid x 3.47 m/s: whole run {work(t >= 0):.2f} J; peak {f[i]:.1f} N at {t[i] * 1e3:.2f} ms")
            continue
        st, e = track
        # Phases by the edge's travel along x: 'crossing' while the edge is inside the stalk's
        # outline (x <= D/2 from its axis), 'after' once it is past the far side.
        edge_x = np.interp(t, st, e[:, 0])
        crossing = edge_x <= half
        j = int(np.argmax(np.where(crossing, f, -np.inf)))
        t_far = t[np.argmax(~crossing)] if (~crossing).any() else float("nan")
        print(f"{name}: trapezoid x 3.47 m/s: whole run {work(t >= 0):.2f} J, edge crossing the stalk "
              f"(x <= {half * 1e3:.1f} mm, to {t_far * 1e3:.2f} ms) {work(crossing):.2f} J, after {work(~crossing):.2f} J; "
              f"peak {f[i]:.1f} N at {t[i] * 1e3:.2f} ms, peak while crossing {f[j]:.1f} N at {t[j] * 1e3:.2f} ms")
        cells = []
        for tt in (0.0, 2e-3, 4e-3, 6e-3, 8e-3, 10e-3, 12e-3, 14e-3, 16e-3):
            k = int(np.argmin(np.abs(st - tt)))
            if abs(st[k] - tt) > 1e-4:
                continue
            cells.append(f"t {st[k] * 1e3:.1f} ms x {e[k][0] * 1e3:.2f} z {e[k][2] * 1e3:.2f}")
        print("  blade edge (mm): " + "; ".join(cells))


def bonds(d, axis):
    h = h5_of(d)
    names = [n.decode() if isinstance(n, bytes) else n for n in h["/bonds/type_names"][()]]
    btype = h["/bonds/type"][()]
    ends = h["/bonds/ends"][()]
    mode = h["/frames/bond_break_mode"][-1]
    brk = h["/frames/bond_break_time"][-1]
    p0 = h["/frames/particle_position"][0]
    mid = 0.5 * (p0[ends[:, 0]] + p0[ends[:, 1]])
    ax = "xyz".index(axis)
    broken = np.isfinite(brk)
    print(f"{os.path.basename(os.path.normpath(d))}: {len(btype)} bonds, {int(broken.sum())} broken "
          f"(last frame t = {h['/frames/time'][-1] * 1e3:.2f} ms)")
    for k, n in enumerate(names):
        sel = btype == k
        s = sel & broken
        c = Counter(int(m) for m in mode[s])
        near = int((s & (np.abs(mid[:, ax]) < 6e-3)).sum())
        times = (f"; broke {brk[s].min() * 1e3:.2f} .. {np.median(brk[s]) * 1e3:.2f} (median) .. "
                 f"{brk[s].max() * 1e3:.2f} ms") if s.any() else ""
        print(f"  {n:16s} {int(sel.sum()):4d} bonds, broken {int(s.sum()):4d} ("
              + ", ".join(f"{MODES[m]} {c.get(m, 0)}" for m in (1, 2, 3))
              + f"), within 6 mm of {axis} = 0: {near}{times}")
    g = h["/series/energy"]
    print("  energy at the end (J): " + ", ".join(f"{k} {g[k][-1]:.3f}" for k in g.keys() if abs(g[k][-1]) >= 0.005))


def bending(d):
    a = curve_of(d)
    x, f = a[:, 0] * 1e3, a[:, 1]
    at = [1, 2, 4, 6, 8, 10, 12, 14, 16, 20, 25, 30, 35, 40, 45, 50]
    print("force (N, mean over +-0.25 mm) at tool travel (mm): "
          + "  ".join(f"{v:g}: {f[np.abs(x - v) < 0.25].mean():.1f}" for v in at))
    i = int(np.argmax(f))
    print(f"peak {f[i]:.1f} N at {x[i]:.2f} mm")
    m = (np.arange(len(f)) <= i) & (f > 0.1 * f[i]) & (f < 0.6 * f[i])
    k, _ = np.polyfit(x[m], f[m], 1)
    r2 = np.corrcoef(x[m], f[m])[0, 1] ** 2
    print(f"rising section (10-60 % of the peak, before it): {x[m].min():.2f} .. {x[m].max():.2f} mm, "
          f"least-squares slope {k:.1f} N/mm, R^2 {r2:.2f}")
    late = (x > 25) & (x <= 50)
    print(f"25-50 mm: mean {f[late].mean():.1f} N, min {f[late].min():.1f} N, max {f[late].max():.1f} N")


def compression(d):
    a = curve_of(d)
    p, f = a[:, 0], a[:, 1]
    at = [5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 74]
    print("force (N, mean over +-1 %) at deflection (%): "
          + "  ".join(f"{v:g}: {f[np.abs(p - v) < 1].mean():.1f}" for v in at))
    m = (p >= 30) & (p <= 75) & (f > 0.5)
    k, c = np.polyfit(p[m], np.log(f[m]), 1)
    r2 = np.corrcoef(p[m], np.log(f[m]))[0, 1] ** 2
    print(f"30-75 %, rows with F > 0.5 N ({int(m.sum())} of {int(((p >= 30) & (p <= 75)).sum())}): "
          f"ln F = {c:.2f} + {k:.4f} p, R^2 {r2:.2f}")
    h = h5_of(d)
    ft = h["/frames/time"][()]
    sp = h["/frames/sphere_position"]
    n = sp.shape[1]
    cells = []
    for i in range(0, len(ft), 4):
        y = sp[i][:, 1]
        cells.append(f"t {ft[i] * 1e3:.0f} ms: {int((np.abs(y) > 0.030).sum())}")
    print(f"spheres (of {n}) with centres outside the 60 mm jaw width (|y| > 30 mm): " + "; ".join(cells))


def details(d, axis, curve_range):
    h = h5_of(d)
    k = "xyz".index(axis)
    names = [n.decode() if isinstance(n, bytes) else n for n in h["/bonds/type_names"][()]]
    ends, btype = h["/bonds/ends"][()], h["/bonds/type"][()]
    p0 = h["/frames/particle_position"][0]
    ca, cb = p0[ends[:, 0], k], p0[ends[:, 1], k]
    cross = (np.minimum(ca, cb) < 0) & (np.maximum(ca, cb) > 0)
    intact = h["/frames/bond_intact"][-1] > 0
    print(f"{os.path.basename(os.path.normpath(d))}: bonds across {axis} = 0: {int(cross.sum())} ("
          + ", ".join(f"{n} {int((cross & (btype == i)).sum())}" for i, n in enumerate(names))
          + "); intact at the end: "
          + ", ".join(f"{n} {int((cross & intact & (btype == i)).sum())}" for i, n in enumerate(names)))
    if axis == "z":
        ft, sp = h["/frames/time"][()], h["/frames/sphere_position"]
        owner = h["/particles/sphere_particle"][()]
        cells = []
        for i in range(len(ft)):
            ms = ft[i] * 1e3
            if abs(ms - round(ms)) > 1e-3 or round(ms) % 2 != 0:
                continue
            q = sp[i]
            m = (q[:, 0] > 2.54e-3) & (q[:, 2] > 2.5e-3) & (q[:, 2] < 6e-3)
            cells.append(f"t {ft[i] * 1e3:.0f} ms: {int(m.sum())} spheres of {len(set(owner[m]))} particles")
        print("  caught under the fixing unit: " + "; ".join(cells))
    a = curve_of(d)
    x, f = a[:, 0], a[:, 1]
    low = f < 0.5
    best, i = (0.0, 0.0, 0.0), 0
    first = int(np.argmax(f > 0.5))  # ignore the approach before the first touch
    i = first
    while i < len(f):
        if low[i]:
            j = i
            while j < len(f) and low[j]:
                j += 1
            if x[j - 1] - x[i] > best[0]:
                best = (x[j - 1] - x[i], x[i], x[j - 1])
            i = j
        else:
            i += 1
    print(f"  main curve: longest stretch below 0.5 N after the first touch: {best[1]:g} .. {best[2]:g}")
    if curve_range:
        lo, hi = curve_range
        m = (x >= lo) & (x <= hi)
        print(f"  main curve: mean over {lo:g} .. {hi:g}: {f[m].mean():.1f} N ({int(m.sum())} rows)")
    pos, vel = h["/frames/particle_position"][-1], h["/frames/particle_velocity"][-1]
    fell = pos[:, 2] < p0[:, 2].min() - 0.1
    if fell.any():
        speed = np.linalg.norm(vel[fell], axis=1)
        print(f"  fallen: {int(fell.sum())} particles, lowest z {pos[fell, 2].min():.2f} m, largest speed {speed.max():.1f} m/s")
    else:
        print("  fallen: none")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["cut", "bonds", "bending", "compression", "details"])
    ap.add_argument("dirs", nargs="+", help="result folders")
    ap.add_argument("--axis", default="z", choices=["x", "y", "z"], help="bonds: axis of the cut plane / mid-span")
    ap.add_argument("--edge", default="0,0,-815", help="cut: the blade edge in the arm's frame, mm (x,y,z)")
    ap.add_argument("--diameter", type=float, default=24.8, help="cut: the stalk's diameter, mm")
    ap.add_argument("--range", default="", help="details: LO,HI of the main curve's first column for a mean force")
    a = ap.parse_args()
    if a.what == "cut":
        cut(a.dirs, [float(v) for v in a.edge.split(",")], a.diameter)
    else:
        for d in a.dirs:
            rng = [float(v) for v in a.range.split(",")] if a.range else None
            {"bonds": lambda: bonds(d, a.axis), "bending": lambda: bending(d), "compression": lambda: compression(d),
             "details": lambda: details(d, a.axis, rng)}[a.what]()


if __name__ == "__main__":
    main()
