#!/usr/bin/env python3
"""Plot an agridem result as PNG files.

    python3 tools/plot_results.py results/charpy_cutting            # a run's output folder
    python3 tools/plot_results.py results/charpy_cutting/charpy_cutting.h5 -o plots/

Writes, next to the result (or into -o DIR):
  <name>_curve.png    the main curve of the test: force against displacement (bending, with the
                      6th-degree polynomial trend line the study draws), force against
                      deflection in % (compression), cutting force against time (cutting),
                      particle kinetic energy against time (other runs)
  <name>_energy.png   every term of the energy ledger over time, and its residual
  <name>_bonds.png    bonds broken over time

Needs Debian's python3-matplotlib and python3-h5py (layout of the file: docs/output.md).
"""
import argparse
import csv
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCHEMA_VERSION = 1


def find_result(path):
    """The .h5 file of a result folder, or the file itself."""
    if os.path.isdir(path):
        files = sorted(f for f in os.listdir(path) if f.endswith(".h5"))
        if not files:
            sys.exit(f"{path}: no .h5 result file in this folder")
        return os.path.join(path, files[0])
    return path


def read_curve(h5path, name):
    """The main curve CSV beside the result: header and columns."""
    csv_path = os.path.join(os.path.dirname(h5path), f"{name}_curve.csv")
    if not os.path.exists(csv_path):
        return None, None
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]]) if len(rows) > 1 else np.zeros((0, len(header)))
    return header, data


def plot_curve(name, header, data, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    labels = {
        "displacement_m": ("displacement (mm)", 1e3),
        "deflection_pct": ("deflection (% of the diameter)", 1.0),
        "time_s": ("time (ms)", 1e3),
        "force_N": ("force (N)", 1.0),
        "cutting_force_N": ("cutting force (N)", 1.0),
        "particle_kinetic_J": ("particle kinetic energy (J)", 1.0),
    }
    xlabel, xs = labels.get(header[0], (header[0], 1.0))
    ylabel, ys = labels.get(header[1], (header[1], 1.0))
    x, y = data[:, 0] * xs, data[:, 1] * ys
    ax.plot(x, y, lw=1.0, label="simulation")
    if header[0] == "displacement_m" and len(x) > 7:
        # The study's trend line: a 6th-degree polynomial fitted to force against displacement.
        coeffs = np.polyfit(x, y, 6)
        ax.plot(x, np.polyval(coeffs, x), "--", lw=1.2, label="6th-degree polynomial trend")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(name)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("result", help="result folder or .h5 file")
    parser.add_argument("-o", "--output", help="folder for the PNG files (default: beside the result)")
    args = parser.parse_args()

    h5path = find_result(args.result)
    outdir = args.output or os.path.dirname(os.path.abspath(h5path))
    os.makedirs(outdir, exist_ok=True)
    with h5py.File(h5path, "r") as f:
        version = int(f.attrs.get("schema_version", -1))
        if version != SCHEMA_VERSION:
            print(f"warning: {h5path}: schema_version {version}, this script reads {SCHEMA_VERSION}", file=sys.stderr)
        name = f.attrs["scenario_name"]
        name = name.decode() if isinstance(name, bytes) else str(name)
        t = f["/series/time"][:]
        energy = {k: f["/series/energy"][k][:] for k in f["/series/energy"].keys()}
        broken = f["/series/bonds_broken"][:]
        status = f.attrs.get("status", "")
        status = status.decode() if isinstance(status, bytes) else str(status)

    written = []
    header, data = read_curve(h5path, name)
    if header is not None and len(data) > 0:
        out = os.path.join(outdir, f"{name}_curve.png")
        plot_curve(name, header, data, out)
        written.append(out)

    fig, (ax, axr) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for key, values in sorted(energy.items()):
        if key == "residual" or not np.any(values):
            continue
        ax.plot(t * 1e3, values, lw=1.0, label=key)
    ax.set_ylabel("energy (J)")
    ax.set_title(f"{name}: energy ledger ({status})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    axr.plot(t * 1e3, energy.get("residual", np.zeros_like(t)), color="k", lw=1.0)
    axr.set_ylabel("residual (J)")
    axr.set_xlabel("time (ms)")
    axr.grid(True, alpha=0.3)
    fig.tight_layout()
    out = os.path.join(outdir, f"{name}_energy.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    written.append(out)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.step(t * 1e3, broken, where="post")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("bonds broken")
    ax.set_title(name)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    out = os.path.join(outdir, f"{name}_bonds.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    written.append(out)

    for w in written:
        print(w)


if __name__ == "__main__":
    main()
