#!/usr/bin/env python3
"""Writes meshes/example_blade_inch.obj: a cutting blade drawn as a CAD user might, in INCHES,
with its own frame (not the rig's), for the example of a part made of several meshes
(scenarios/charpy_cutting_obj_blade.yaml, docs/scenarios.md "Parts of several meshes").

The blade's frame (inches):
  - the cutting edge runs along +x, from x = 0 to x = 2.5 (63.5 mm wide);
  - the blade cuts towards +y: back face at y = 0, edge at y = 3.5 (88.9 mm deep);
  - lower face at z = 0, upper face at z = 5/16 (7.9375 mm thick); the edge is at z = 3/16, not
    on the mid-plane: a lower bevel rising 3/16 over the last 5/8 (16.7 deg) and an upper bevel
    falling 1/8 over the last 3/8 (18.4 deg), 35.1 deg included;
  - the origin is the lower back corner, not the edge.

Closed, triangles counter-clockwise seen from outside (the script checks both and the volume,
1.01171875 in^2 x 2.5 in = 2.529296875 in^3). Python 3 standard library only:

    python3 tools/make_obj_blade.py           # rewrites meshes/example_blade_inch.obj
    python3 tools/make_obj_blade.py --check   # exits 1 if the file differs from what it writes
"""
import os
import sys

WIDTH = 2.5  # along x, the edge's length (in)
# The section in the (y, z) plane, counter-clockwise seen from +x (in): back lower corner, start
# of the lower bevel, the edge, start of the upper bevel, back upper corner.
SECTION = [(0.0, 0.0), (2.875, 0.0), (3.5, 0.1875), (3.125, 0.3125), (0.0, 0.3125)]

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "meshes", "example_blade_inch.obj")


def blade():
    """Vertices (x, y, z) and triangles (0-based, outward) of the prism over SECTION."""
    n = len(SECTION)
    vertices = [(0.0, y, z) for (y, z) in SECTION] + [(WIDTH, y, z) for (y, z) in SECTION]
    triangles = []
    # Caps: the section is convex, so a fan from its first corner. At x = WIDTH the outward
    # normal is +x (the section's own orientation), at x = 0 it is -x (reversed).
    for k in range(1, n - 1):
        triangles.append((n + 0, n + k, n + k + 1))
        triangles.append((0, k + 1, k))
    # Sides: the quad over section edge k -> k+1, outward for a counter-clockwise section.
    for k in range(n):
        a, b = k, (k + 1) % n
        triangles.append((a, b, n + b))
        triangles.append((a, n + b, n + a))
    return vertices, triangles


def signed_volume(vertices, triangles):
    total = 0.0
    for (i, j, k) in triangles:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = vertices[i], vertices[j], vertices[k]
        total += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return total / 6.0


def check(vertices, triangles):
    directed = {}
    for t in triangles:
        for e in range(3):
            edge = (t[e], t[(e + 1) % 3])
            directed[edge] = directed.get(edge, 0) + 1
    for (a, b), count in directed.items():
        if count != 1 or directed.get((b, a)) != 1:
            sys.exit(f"edge {a}-{b} is not shared by exactly two triangles of opposite orientation")
    area = 0.5 * sum(y0 * z1 - y1 * z0 for (y0, z0), (y1, z1) in zip(SECTION, SECTION[1:] + SECTION[:1]))
    volume = signed_volume(vertices, triangles)
    if abs(volume - area * WIDTH) > 1e-12:
        sys.exit(f"volume {volume} in^3 is not section area x width = {area * WIDTH} in^3")
    return volume


def text(vertices, triangles, volume):
    lines = [
        "# Example cutting blade in INCHES (tools/make_obj_blade.py writes this file).",
        "# Edge along +x (x = 0 .. 2.5 in) at y = 3.5 in, z = 3/16 in; cuts towards +y;",
        "# back face y = 0; faces z = 0 and z = 5/16 in; origin at the lower back corner.",
        f"# Closed, outward triangles; volume {volume:.9f} in^3.",
        "o example_blade_inch",
    ]
    lines += [f"v {x:g} {y:g} {z:g}" for (x, y, z) in vertices]
    lines += [f"f {i + 1} {j + 1} {k + 1}" for (i, j, k) in triangles]
    return "\n".join(lines) + "\n"


def main():
    vertices, triangles = blade()
    volume = check(vertices, triangles)
    content = text(vertices, triangles, volume)
    steel = 7850.0 * volume * 0.0254 ** 3
    if "--check" in sys.argv[1:]:
        with open(OUT) as f:
            same = f.read() == content
        print(f"{os.path.relpath(OUT)}: {'up to date' if same else 'DIFFERS from the generator'}")
        sys.exit(0 if same else 1)
    with open(OUT, "w") as f:
        f.write(content)
    print(f"{os.path.relpath(OUT)}: {len(vertices)} vertices, {len(triangles)} triangles, "
          f"{volume:.6f} in^3 = {volume * 0.0254 ** 3 * 1e6:.4f} cm^3, steel {steel:.4f} kg")


if __name__ == "__main__":
    main()
