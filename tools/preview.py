#!/usr/bin/env python3
"""Draw the set-up of an agridem scenario before its run: `agridem preview` calls this.

    /usr/bin/python3 tools/preview.py GEOMETRY.json -o setup.png

GEOMETRY.json is what `agridem preview` writes (the parts' triangles in the world frame at
t = 0 and, for a hinged test part, where it meets the specimen; the specimen's sphere centres
and radii; unit m). The PNG has three axis views (x-z, y-z, x-y), to scale with equal axes in
mm, every part filled in its colour and named, the specimen's spheres as circles, and a hinged
part at the moment of impact as a lighter outline. It is written under a temporary name and
renamed, so a PNG of that name is always whole.

Needs Debian's python3-matplotlib (apt-get install python3-matplotlib).
"""
import argparse
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    from matplotlib.collections import EllipseCollection, PolyCollection  # noqa: E402
except ImportError as error:  # the message names the module and the package
    sys.exit("preview.py: the Python module %s is missing: apt-get install python3-matplotlib" % error.name)

# (title, horizontal axis, vertical axis): indices into (x, y, z).
VIEWS = [("front: x-z (looking along +y)", 0, 2), ("side: y-z (looking along -x)", 1, 2),
         ("top: x-y (looking along -z)", 0, 1)]
AXIS_NAMES = "xyz"
COLOURS = ["#4c72b0", "#55a868", "#c44e52", "#8172b2", "#ccb974", "#64b5cd", "#8c8c8c", "#dd8452"]
SPECIMEN_COLOUR = "#b5882f"


def projected(vertices, triangles, h, v):
    """Triangles of one part projected on the (h, v) plane, in mm."""
    return [[(vertices[i][h] * 1e3, vertices[i][v] * 1e3) for i in tri] for tri in triangles]


def draw_view(ax, geometry, title, h, v):
    lo = [float("inf"), float("inf")]
    hi = [-float("inf"), -float("inf")]

    def grow(points):
        for x, y in points:
            lo[0], lo[1] = min(lo[0], x), min(lo[1], y)
            hi[0], hi[1] = max(hi[0], x), max(hi[1], y)

    # Smaller parts over larger ones, so that a flywheel does not hide the fixing unit.
    def size(part):
        xs = [p[h] for p in part["vertices"]] or [0.0]
        ys = [p[v] for p in part["vertices"]] or [0.0]
        return (max(xs) - min(xs)) * (max(ys) - min(ys))

    order = sorted(range(len(geometry["parts"])), key=lambda k: -size(geometry["parts"][k]))
    for layer, k in enumerate(order):
        part = geometry["parts"][k]
        colour = COLOURS[k % len(COLOURS)]
        polys = projected(part["vertices"], part["triangles"], h, v)
        ax.add_collection(PolyCollection(polys, facecolors=colour, edgecolors="none", alpha=0.7,
                                         zorder=1 + 0.01 * layer))
        if part["vertices_at_impact"]:
            at_impact = projected(part["vertices_at_impact"], part["triangles"], h, v)
            ax.add_collection(PolyCollection(at_impact, facecolors="none", edgecolors=colour, linewidths=0.2,
                                             alpha=0.5, zorder=2))
            for poly in at_impact:
                grow(poly)
        points = [p for poly in polys for p in poly]
        grow(points)
        if points:
            # The name just above the part, so that it hides nothing of a small part.
            cx = sum(p[0] for p in points) / len(points)
            top = max(p[1] for p in points)
            ax.text(cx, top, part["name"], ha="center", va="bottom", fontsize=8, zorder=5,
                    bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor=colour, alpha=0.85))
    centres = geometry["sphere_centers"]
    if centres:
        xy = [(c[h] * 1e3, c[v] * 1e3) for c in centres]
        diameters = [2e3 * r for r in geometry["sphere_radii"]]
        ax.add_collection(EllipseCollection(diameters, diameters, 0.0, units="xy", offsets=xy,
                                            offset_transform=ax.transData, facecolors=SPECIMEN_COLOUR,
                                            edgecolors="#5a4010", linewidths=0.3, alpha=0.5, zorder=3))
        grow([(x - d / 2, y - d / 2) for (x, y), d in zip(xy, diameters)])
        grow([(x + d / 2, y + d / 2) for (x, y), d in zip(xy, diameters)])
    if lo[0] <= hi[0]:
        margin = 0.05 * max(hi[0] - lo[0], hi[1] - lo[1], 1e-3)
        ax.set_xlim(lo[0] - margin, hi[0] + margin)
        ax.set_ylim(lo[1] - margin, hi[1] + margin)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(AXIS_NAMES[h] + " (mm)")
    ax.set_ylabel(AXIS_NAMES[v] + " (mm)")
    ax.grid(True, linewidth=0.3, alpha=0.5)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("geometry", help="JSON written by agridem preview")
    parser.add_argument("-o", "--output", required=True, help="PNG file to write")
    args = parser.parse_args()
    with open(args.geometry) as f:
        geometry = json.load(f)
    fig, axes = plt.subplots(2, 2, figsize=(12, 10))
    for ax, (title, h, v) in zip([axes[0][0], axes[0][1], axes[1][0]], VIEWS):
        draw_view(ax, geometry, title, h, v)
    notes = axes[1][1]
    notes.axis("off")
    lines = ["scenario: " + geometry["scenario"], "at t = 0 (world frame, to scale)",
             "specimen: %d spheres" % len(geometry["sphere_centers"])]
    if geometry.get("impact_time_s") is not None:
        lines.append("the test part meets the specimen at t = %.4g ms" % (geometry["impact_time_s"] * 1e3))
        if any(part["vertices_at_impact"] for part in geometry["parts"]):
            lines.append("outline: the hinged test part at that moment")
    notes.text(0.02, 0.97, "\n".join(lines), fontsize=11, transform=notes.transAxes, va="top", linespacing=1.6)
    for k, part in enumerate(geometry["parts"]):
        notes.text(0.02, 0.97 - 0.065 * (len(lines) + 1 + k), "\u25a0 " + part["name"],
                   color=COLOURS[k % len(COLOURS)], fontsize=11, transform=notes.transAxes, va="top")
    fig.tight_layout()
    out = os.path.abspath(args.output)
    temporary = "%s.tmp-%d" % (out, os.getpid())
    try:
        fig.savefig(temporary, format="png", dpi=110)
        os.replace(temporary, out)
    except OSError as error:
        if os.path.exists(temporary):
            os.remove(temporary)
        sys.exit("preview.py: cannot write %s: %s" % (args.output, error.strerror))
    return 0


if __name__ == "__main__":
    sys.exit(main())
