#!/usr/bin/env python3
"""Plot the table of an agridem study (agridem sweep / agridem calibrate) as PNG files.

    /usr/bin/python3 tools/plot_study.py results/charpy_speed_gap           # the study's DIR
    /usr/bin/python3 tools/plot_study.py results/charpy_speed_gap -o plots/

Writes into DIR/plots/ (or -o DIR):
  <output>__vs__<key>.png   each output of DIR/results.csv against each varied key with
                            numbers (one point per case; the other keys' values in the legend
                            when there are two keys)
  convergence.png           a calibration's objective per evaluation and the best so far
                            (DIR/convergence.csv)

Needs Debian's python3-matplotlib (docs/studies.md).
"""
import argparse
import csv
import os
import re
import sys

# A python3 without matplotlib starts the script again under Debian's, or says what to install.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from agridem._modules import run_with_modules  # noqa: E402  (standard library only)

run_with_modules(("matplotlib",), __file__, sys.argv[1:])

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Columns of the table that are not the study's varied keys or outputs.
FIXED = {"case", "status", "exit_code", "wall_time_s", "objective"}


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"{path}: empty table")
    return rows[0], rows[1:]


def safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study_dir", help="the folder agridem sweep or calibrate wrote (-o DIR)")
    parser.add_argument("-o", "--output", help="folder of the PNG files (default: STUDY_DIR/plots)")
    args = parser.parse_args()
    table = os.path.join(args.study_dir, "results.csv")
    if not os.path.isfile(table):
        sys.exit(f"{table}: not found (is {args.study_dir} the -o folder of agridem sweep?)")
    header, rows = read_table(table)
    out = args.output or os.path.join(args.study_dir, "plots")
    os.makedirs(out, exist_ok=True)

    # Varied keys come right after "case", up to the first output; a key column holds the key
    # path (with a '.'), an output a summary name (no '.').
    keys = [c for c in header[1:] if c not in FIXED and "." in c.split(" [")[0]]
    outputs = [c for c in header[1:] if c not in FIXED and c not in keys]
    numeric_keys = [k for k in keys if all(number(r[header.index(k)]) is not None for r in rows)]
    written = []
    for o in outputs:
        oi = header.index(o)
        for k in numeric_keys:
            ki = header.index(k)
            others = [x for x in keys if x != k]
            fig, ax = plt.subplots(figsize=(6, 4))
            groups = {}
            for r in rows:
                y = number(r[oi])
                if y is None:
                    continue
                label = ", ".join(f"{x} = {r[header.index(x)]}" for x in others) if len(others) == 1 else ""
                groups.setdefault(label, []).append((number(r[ki]), y))
            for label, points in sorted(groups.items()):
                points.sort()
                ax.plot([p[0] for p in points], [p[1] for p in points], "o-", label=label or None)
            ax.set_xlabel(k)
            ax.set_ylabel(o)
            if any(label for label in groups):
                ax.legend(fontsize=7)
            ax.grid(True, alpha=0.3)
            fig.tight_layout()
            name = os.path.join(out, f"{safe(o)}__vs__{safe(k)}.png")
            fig.savefig(name, dpi=120)
            plt.close(fig)
            written.append(name)

    conv = os.path.join(args.study_dir, "convergence.csv")
    if os.path.isfile(conv):
        h, crow = read_table(conv)
        e = [number(r[h.index("evaluation")]) for r in crow]
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.semilogy(e, [number(r[h.index("objective")]) for r in crow], "o", label="evaluation")
        ax.semilogy(e, [number(r[h.index("best_objective")]) for r in crow], "-", label="best so far")
        ax.set_xlabel("evaluation")
        ax.set_ylabel("weighted mean squared relative error")
        ax.legend()
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        name = os.path.join(out, "convergence.png")
        fig.savefig(name, dpi=120)
        plt.close(fig)
        written.append(name)
    for w in written:
        print(w)
    if not written:
        print(f"{table}: no numeric output against a numeric key to plot")


if __name__ == "__main__":
    main()
