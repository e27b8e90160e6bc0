#!/usr/bin/env python3
"""Generate the machine-part meshes in meshes/ (binary STL, unit mm, closed and outward).

Python 3 standard library only. Change a dimension in PARTS below and run

    python3 tools/make_meshes.py            # writes meshes/*.stl and prints a table
    python3 tools/make_meshes.py --check    # only prints the table (mass properties in steel)

Every part is built from prisms (a simple polygon extruded along an axis, optionally sheared),
each a closed shell with triangles counter-clockwise seen from outside. A part made of several
shells (the flywheel arm) has shells that touch or stand apart but never overlap, so its volume
integrals are the sums over the shells. Frames and dimensions are listed in meshes/README.md.
"""
import math
import os
import struct
import sys

STEEL = 7850.0  # kg/m^3, for the printed mass table only

# ---------------------------------------------------------------------------------------------
# Geometry: polygons, prisms, meshes
# ---------------------------------------------------------------------------------------------


def polygon_area(poly):
    """Signed area of a 2D polygon (positive when counter-clockwise)."""
    return 0.5 * sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                     for i in range(len(poly)))


def ear_clip(poly):
    """Triangulate a simple counter-clockwise polygon; returns index triples (CCW)."""
    idx = list(range(len(poly)))
    tris = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def inside(p, a, b, c):
        return cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0

    guard = 0
    while len(idx) > 3 and guard < 10000:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 1e-12:
                continue  # reflex or flat corner: not an ear
            if any(inside(poly[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append((i0, i1, i2))
            idx.pop(k)
            break
        else:
            raise ValueError("polygon is not simple or not counter-clockwise")
    tris.append(tuple(idx))
    return tris


# Right-handed maps from prism coordinates (u, v, w) to (x, y, z): w is the extrusion axis.
AXES = {
    "x": lambda u, v, w: (w, u, v),  # u = y, v = z
    "y": lambda u, v, w: (v, w, u),  # u = z, v = x
    "z": lambda u, v, w: (u, v, w),
}


class Mesh:
    """Vertices (mm) and triangles (index triples, CCW seen from outside)."""

    def __init__(self):
        self.vertices = []
        self.triangles = []

    def add_prism(self, poly, axis, w0, w1, offset=(0.0, 0.0, 0.0), shear=(0.0, 0.0)):
        """Extrude the CCW polygon poly [(u, v)] from w0 to w1 along `axis`.

        shear = (du/dw, dv/dw) slants the prism (an oblique blade edge)."""
        if polygon_area(poly) <= 0:
            raise ValueError("polygon must be counter-clockwise")
        if w1 <= w0:
            raise ValueError("w1 must exceed w0")
        to_xyz = AXES[axis]
        n = len(poly)
        base = len(self.vertices)
        for w in (w0, w1):
            for (u, v) in poly:
                x, y, z = to_xyz(u + shear[0] * w, v + shear[1] * w, w)
                self.vertices.append((x + offset[0], y + offset[1], z + offset[2]))
        caps = ear_clip(poly)
        for (a, b, c) in caps:
            self.triangles.append((base + a, base + c, base + b))          # bottom, normal -w
            self.triangles.append((base + n + a, base + n + b, base + n + c))  # top, normal +w
        for i in range(n):
            j = (i + 1) % n
            a0, b0, a1, b1 = base + i, base + j, base + n + i, base + n + j
            self.triangles.append((a0, b0, b1))
            self.triangles.append((a0, b1, a1))
        return self

    def add_box(self, lo, hi):
        """Axis-aligned box from corner lo to corner hi (mm)."""
        poly = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
        return self.add_prism(poly, "z", lo[2], hi[2])

    def add_cylinder(self, radius, axis, w0, w1, center_uv=(0.0, 0.0), segments=48):
        """Cylinder of `radius` along `axis` from w0 to w1, centre (u, v) in the prism plane."""
        poly = [(center_uv[0] + radius * math.cos(2 * math.pi * k / segments),
                 center_uv[1] + radius * math.sin(2 * math.pi * k / segments)) for k in range(segments)]
        return self.add_prism(poly, axis, w0, w1)

    def extend(self, other, offset=(0.0, 0.0, 0.0)):
        base = len(self.vertices)
        self.vertices += [(x + offset[0], y + offset[1], z + offset[2]) for (x, y, z) in other.vertices]
        self.triangles += [(a + base, b + base, c + base) for (a, b, c) in other.triangles]
        return self


def mass_properties(mesh, density, unit=0.001):
    """Volume (m^3), mass (kg), COM (m) and inertia about the COM (kg m^2) by the divergence
    theorem (Eberly 2002), the same formulas as machine/mass_properties.cpp."""
    s = [0.0] * 10
    for (i0, i1, i2) in mesh.triangles:
        p0, p1, p2 = ([c * unit for c in mesh.vertices[i]] for i in (i0, i1, i2))
        a1, b1, c1 = (p1[k] - p0[k] for k in range(3))
        a2, b2, c2 = (p2[k] - p0[k] for k in range(3))
        d = (b1 * c2 - b2 * c1, a2 * c1 - a1 * c2, a1 * b2 - a2 * b1)
        f = []
        for k in range(3):
            w0, w1, w2 = p0[k], p1[k], p2[k]
            t0 = w0 + w1
            f1 = t0 + w2
            t1 = w0 * w0
            t2 = t1 + w1 * t0
            f2 = t2 + w2 * f1
            f3 = w0 * t1 + w1 * t2 + w2 * f2
            f.append((f1, f2, f3, f2 + w0 * (f1 + w0), f2 + w1 * (f1 + w1), f2 + w2 * (f1 + w2)))
        s[0] += d[0] * f[0][0]
        for k in range(3):
            s[1 + k] += d[k] * f[k][1]
            s[4 + k] += d[k] * f[k][2]
        s[7] += d[0] * (p0[1] * f[0][3] + p1[1] * f[0][4] + p2[1] * f[0][5])
        s[8] += d[1] * (p0[2] * f[1][3] + p1[2] * f[1][4] + p2[2] * f[1][5])
        s[9] += d[2] * (p0[0] * f[2][3] + p1[0] * f[2][4] + p2[0] * f[2][5])
    scale = [1 / 6] + [1 / 24] * 3 + [1 / 60] * 3 + [1 / 120] * 3
    s = [v * k for v, k in zip(s, scale)]
    vol = s[0]
    com = (s[1] / vol, s[2] / vol, s[3] / vol)
    ixx = density * (s[5] + s[6] - vol * (com[1] ** 2 + com[2] ** 2))
    iyy = density * (s[4] + s[6] - vol * (com[2] ** 2 + com[0] ** 2))
    izz = density * (s[4] + s[5] - vol * (com[0] ** 2 + com[1] ** 2))
    return vol, density * vol, com, (ixx, iyy, izz)


def check_closed(mesh, name):
    """Every directed edge once and its reverse once: closed and consistently oriented."""
    edges = {}
    for (a, b, c) in mesh.triangles:
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    bad = [e for e, n in edges.items() if n != 1 or edges.get((e[1], e[0]), 0) != 1]
    if bad:
        raise ValueError(f"{name}: {len(bad)} bad edges")


def write_binary_stl(path, mesh, title):
    with open(path, "wb") as f:
        f.write(title.encode("ascii")[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(mesh.triangles)))
        for (a, b, c) in mesh.triangles:
            p, q, r = mesh.vertices[a], mesh.vertices[b], mesh.vertices[c]
            u = [q[k] - p[k] for k in range(3)]
            v = [r[k] - p[k] for k in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<12fH", *(x / ln for x in n), *p, *q, *r, 0))


# ---------------------------------------------------------------------------------------------
# The parts (all dimensions in mm)
# ---------------------------------------------------------------------------------------------

# Charpy flywheel arm: pivot at the origin, hinge axis +y, hanging along -z; blade edge along y.
ARM = dict(hub_radius=40.0, hub_length=60.0,
           bar_width=40.0, bar_thickness=20.0, bar_bottom=-500.0,
           disc_radius=120.0, disc_thickness=140.0,
           holder_x=(-150.0, -90.0), holder_width=70.0, holder_z=(-830.0, -700.0))
# Cutting blade: origin at the middle of the edge, edge along y, cutting towards +x, the wedge
# behind it towards -x, symmetric about z = 0.
BLADE = dict(width=60.0, depth=90.0, thickness=10.0, half_angle_deg=15.0)
# A keener wedge for the blades' comparison (docs/validation.md §4): 20 degrees included, the same
# width, depth, thickness and edge position, so its full 10 mm is reached further behind the edge
# (28.36 mm instead of 18.66 mm); on the same arm in charpy_arm_with_blade_wedge20.stl.
WEDGE20_HALF_ANGLE_DEG = 10.0
# Blade origin (middle of the edge) in the arm frame: straight below the pivot, so that at the
# bottom of the swing the edge moves level (along +x) and the wedge lies flat in the rig's gap;
# its back face (x = -90) sits on the holder's +x face. The blade is 90 mm deep so that the
# holder stays clear of the gripper's jaws (x >= -42.5 mm) until the edge is 47 mm past the
# stalk axis; the disc (bottom 75 mm above the cut plane) clears the fixing unit (top 46 mm).
BLADE_IN_ARM = (0.0, 0.0, -815.0)
ANGLED_BLADE_SKEW_DEG = 20.0         # edge turned about z from the y axis
SERRATED = dict(width=60.0, depth=90.0, thickness=4.0, teeth=6, tooth_depth=4.0)
# Stalk holding in the cutting rig: stalk axis = z through the origin, cut plane z = 0.
STALK_DIAMETER = 24.8
VBLOCK = dict(depth=40.0, width=60.0, notch_half_width=15.0)  # 90 degree V notch
GRIPPER_Z = (-68.0, -8.0)   # two V jaws below the blade (3 mm below its lower face: the blade
                            # tilts by travel / 815 mm on its arc, its back end dips past the bottom)
FIXING_Z = (6.0, 46.0)      # one V block above the blade (1 mm above its upper face), on +x:
                            # the counter-edge the stalk is sheared against, the study's minimal gap
# Three-point bending: stalk along x, supports and tool along y.
SUPPORT = dict(radius=10.0, length=60.0)
TOOL = dict(nose_radius=10.0, height=40.0, width=60.0)
# Catch tray under the supports: a plate with a rim, origin at the centre of the plate's top
# face. Long and wide enough to catch what falls off the supports and the stalk's ends
# (internode 120.63 mm); the rim stops the pieces that snap away sideways at a few m/s (a flat
# 500 x 400 mm plate let 2 of them fly past its edges in a x10 bending run).
FLOOR = dict(length=500.0, width=400.0, thickness=10.0, rim_height=100.0, rim_thickness=10.0)
# Side compression: two flat jaws.
JAW = dict(length=150.0, width=60.0, thickness=10.0)


def blade_section(half_angle_deg):
    """Wedge cross-section in the (u = z, v = x) plane of a y prism, CCW."""
    t = BLADE["thickness"] / 2
    bevel = t / math.tan(math.radians(half_angle_deg))
    depth = BLADE["depth"]
    # (u = z, v = x): edge at (0, 0), back face at x = -depth.
    poly = [(0.0, 0.0), (t, -bevel), (t, -depth), (-t, -depth), (-t, -bevel)]
    return poly if polygon_area(poly) > 0 else poly[::-1]


def make_blade(shear=0.0, half_angle_deg=BLADE["half_angle_deg"]):
    w = BLADE["width"] / 2
    return Mesh().add_prism(blade_section(half_angle_deg), "y", -w, w, shear=(0.0, shear))


def make_serrated_blade():
    """Flat plate with triangular teeth on its +x edge, in the x-y plane, thickness along z."""
    s = SERRATED
    w, n, d = s["width"], s["teeth"], s["tooth_depth"]
    pitch = w / n
    poly = [(-s["depth"], -w / 2)]
    for k in range(n):
        y0 = -w / 2 + k * pitch
        poly += [(-d, y0), (0.0, y0 + pitch / 2)]
    poly += [(-d, w / 2), (-s["depth"], w / 2)]
    # (x, y) polygon traversed with increasing y on the +x side: counter-clockwise.
    t = s["thickness"] / 2
    return Mesh().add_prism(poly, "z", -t, t)


def make_arm():
    a = ARM
    m = Mesh()
    m.add_cylinder(a["hub_radius"], "y", -a["hub_length"] / 2, a["hub_length"] / 2)
    m.add_box((-a["bar_width"] / 2, -a["bar_thickness"] / 2, a["bar_bottom"]),
              (a["bar_width"] / 2, a["bar_thickness"] / 2, -a["hub_radius"]))
    disc_center_z = a["bar_bottom"] - a["disc_radius"]
    # y prism: (u, v) = (z, x)
    m.add_cylinder(a["disc_radius"], "y", -a["disc_thickness"] / 2, a["disc_thickness"] / 2,
                   center_uv=(disc_center_z, 0.0), segments=96)
    m.add_box((a["holder_x"][0], -a["holder_width"] / 2, a["holder_z"][0]),
              (a["holder_x"][1], a["holder_width"] / 2, a["holder_z"][1]))
    return m


def make_vblock(side, z0, z1):
    """V block with its notch facing the stalk axis; side = +1 (block on +x) or -1 (on -x)."""
    v = VBLOCK
    r = STALK_DIAMETER / 2
    apex_gap = r * math.sqrt(2.0)            # stalk centre to V apex for a 90 degree V
    h = v["notch_half_width"]
    a = apex_gap - h                          # front face x (block on +x)
    w = v["width"] / 2
    poly = [(a, -w), (a + v["depth"], -w), (a + v["depth"], w), (a, w), (a, h), (a + h, 0.0), (a, -h)]
    if side < 0:
        poly = [(-x, y) for (x, y) in reversed(poly)]  # mirror in x and keep CCW
    return Mesh().add_prism(poly, "z", z0, z1)


def make_support():
    s = SUPPORT
    return Mesh().add_cylinder(s["radius"], "y", -s["length"] / 2, s["length"] / 2)


def make_tool():
    """Bending tool: half-round nose (lowest point at the origin) under a rectangular body."""
    t = TOOL
    r = t["nose_radius"]
    segments = 24
    # (u = z, v = x) section, CCW: the arc from x = +r to x = -r through the bottom, then up.
    arc = [(r - r * math.sin(math.pi * k / segments), r * math.cos(math.pi * k / segments))
           for k in range(segments + 1)]
    # arc runs from (z=r, x=r) via (0, 0) to (z=r, x=-r); close over the top.
    poly = [(t["height"], -r), (t["height"], r)] + arc
    if polygon_area(poly) < 0:
        poly.reverse()
    return Mesh().add_prism(poly, "y", -t["width"] / 2, t["width"] / 2)


def make_floor():
    """Plate z -thickness .. 0 and four rim walls on it, up to rim_height: five closed boxes
    0.1 mm apart (no shared edges, so every edge has exactly two triangles; no sphere fits
    through a 0.1 mm slit)."""
    f = FLOOR
    hx, hy, w, h, gap = f["length"] / 2, f["width"] / 2, f["rim_thickness"], f["rim_height"], 0.1
    m = Mesh().add_box((-hx, -hy, -f["thickness"]), (hx, hy, 0.0))
    m.add_box((-hx, -hy, gap), (-hx + w, hy, h))
    m.add_box((hx - w, -hy, gap), (hx, hy, h))
    m.add_box((-hx + w + gap, -hy, gap), (hx - w - gap, -hy + w, h))
    m.add_box((-hx + w + gap, hy - w, gap), (hx - w - gap, hy, h))
    return m


def make_jaw():
    j = JAW
    return Mesh().add_box((-j["length"] / 2, -j["width"] / 2, 0.0), (j["length"] / 2, j["width"] / 2, j["thickness"]))


def build_parts():
    arm = make_arm()
    arm_with_blade = Mesh().extend(arm).extend(make_blade(), BLADE_IN_ARM)
    # The same arm with the serrated plate in the blade's place (tooth tips where the edge was):
    # a whole-part swap for scenarios/charpy_cutting_serrated.yaml (docs/new-cutter.md).
    arm_with_serrated = Mesh().extend(arm).extend(make_serrated_blade(), BLADE_IN_ARM)
    # The 20 degree wedge in the study's blade's place (the same edge line, the same back face):
    # scenarios/charpy_cutting_wedge20.yaml.
    arm_with_wedge20 = Mesh().extend(arm).extend(make_blade(half_angle_deg=WEDGE20_HALF_ANGLE_DEG), BLADE_IN_ARM)
    gripper = Mesh().extend(make_vblock(+1, *GRIPPER_Z)).extend(make_vblock(-1, *GRIPPER_Z))
    return {
        "charpy_arm.stl": arm,
        "charpy_arm_with_blade.stl": arm_with_blade,
        "charpy_arm_with_serrated_blade.stl": arm_with_serrated,
        "charpy_arm_with_blade_wedge20.stl": arm_with_wedge20,
        "charpy_blade.stl": make_blade(),
        "charpy_blade_angled.stl": make_blade(math.tan(math.radians(ANGLED_BLADE_SKEW_DEG))),
        "charpy_blade_serrated.stl": make_serrated_blade(),
        "cutting_gripper.stl": gripper,
        "cutting_fixing_unit.stl": make_vblock(+1, *FIXING_Z),
        "bending_support.stl": make_support(),
        "bending_tool.stl": make_tool(),
        "bending_floor.stl": make_floor(),
        "press_jaw.stl": make_jaw(),
    }


def main():
    out_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "meshes")
    check_only = "--check" in sys.argv
    print(f"{'file':28s} {'tris':>5s} {'size x,y,z (mm)':>24s} {'mass (kg, steel)':>17s}  COM (mm)")
    for name, mesh in build_parts().items():
        check_closed(mesh, name)
        vol, mass, com, inertia = mass_properties(mesh, STEEL)
        if vol <= 0:
            raise ValueError(f"{name}: volume {vol} <= 0 (inward triangles)")
        lo = [min(v[k] for v in mesh.vertices) for k in range(3)]
        hi = [max(v[k] for v in mesh.vertices) for k in range(3)]
        size = ",".join(f"{hi[k] - lo[k]:.1f}" for k in range(3))
        print(f"{name:28s} {len(mesh.triangles):5d} {size:>24s} {mass:17.4f}  "
              f"({com[0] * 1e3:.1f}, {com[1] * 1e3:.1f}, {com[2] * 1e3:.1f})  I_com diag {inertia}")
        if not check_only:
            write_binary_stl(os.path.join(out_dir, name), mesh, f"agridem {name} (mm) tools/make_meshes.py")
    # The flywheel arm as a pendulum (steel, with its blade): the study's wedge and the 20 degree one.
    parts = build_parts()
    for name in ("charpy_arm_with_blade.stl", "charpy_arm_with_blade_wedge20.stl"):
        vol, mass, com, inertia = mass_properties(parts[name], STEEL)
        d = math.hypot(com[0], com[2])
        i_o = inertia[1] + mass * (com[0] ** 2 + com[2] ** 2)
        l_s = math.hypot(BLADE_IN_ARM[0], BLADE_IN_ARM[2]) / 1000.0
        v = 3.47
        ke = 0.5 * i_o * (v / l_s) ** 2
        alpha = math.degrees(math.acos(1 - ke / (mass * 9.80665 * d)))
        print(f"{name}: m = {mass:.3f} kg, d = {d * 1e3:.1f} mm, I_O = {i_o:.4f} kg m^2, "
              f"l_s = {l_s * 1e3:.1f} mm; at {v} m/s: KE = {ke:.1f} J, release angle {alpha:.2f} deg")


if __name__ == "__main__":
    main()
