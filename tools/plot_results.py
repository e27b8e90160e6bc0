#!/usr/bin/env python3
"""Plot an agridem result as PNG files (with the plot helpers of python/agridem, docs/python.md).

    python3 tools/plot_results.py results/charpy_cutting            # a run's output folder
    python3 tools/plot_results.py results/charpy_cutting/charpy_cutting.h5 -o plots/
    python3 tools/plot_results.py results/charpy_cutting --frame 3 --plane xz

Writes, next to the result (or into -o DIR):
  <name>_curve.png    the main curve of the test: force against displacement (bending, with the
                      6th-degree polynomial trend line the study draws), force against
                      deflection in % (compression), cutting force against time (cutting),
                      particle kinetic energy against time (other runs)
  <name>_energy.png   the energy ledger over time: the machine bodies' terms and the total, the
                      particle-side terms on an axis of their own, and the residual
  <name>_bonds.png    bonds broken over time
  <name>_frame.png    the last frame (or --frame N): spheres, bonds (broken ones red), meshes

Needs numpy, h5py, pandas and matplotlib: Debian's python3-numpy, python3-h5py, python3-pandas
and python3-matplotlib (tools/setup.sh). Run by another python3 that lacks them (a pyenv, a
virtual environment), it starts again under Debian's /usr/bin/python3.
"""
import argparse
import os
import sys
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from agridem._modules import run_with_modules  # noqa: E402  (standard library only)

run_with_modules(("numpy", "h5py", "pandas", "matplotlib"), __file__, sys.argv[1:])

import agridem  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("result", help="result folder or .h5 file")
    parser.add_argument("-o", "--output", help="folder for the PNG files (default: beside the result)")
    parser.add_argument("--frame", type=int, default=-1, help="frame of <name>_frame.png (default: the last)")
    parser.add_argument("--plane", help="plane of the frame view: xy, xz or yz (default: the specimen's widest)")
    args = parser.parse_args()

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", agridem.IncompleteResultWarning)
        try:
            result = agridem.load(args.result)
        except agridem.ResultError as e:
            sys.exit(f"plot_results.py: {e}")
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    from agridem import plots  # matplotlib: only once there is something to draw
    with result:
        outdir = args.output or result.folder
        written = plots.save_all(result, outdir)
        if args.frame != -1 or args.plane:
            if not -len(result.frames) <= args.frame < len(result.frames):
                sys.exit(f"plot_results.py: --frame {args.frame}: the result has {len(result.frames)} frames")
            ax = plots.frame(result, args.frame, plane=args.plane)
            path = os.path.join(outdir, f"{result.name}_frame.png")
            ax.figure.savefig(path, dpi=120)
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
