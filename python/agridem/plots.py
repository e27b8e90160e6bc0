"""Plots of an agridem result (matplotlib; tools/plot_results.py draws its PNGs with these).

    import agridem
    r = agridem.load("results/charpy_cutting")
    agridem.plots.energy(r).savefig("energy.png")
    agridem.plots.save_all(r, "plots/")            # every plot as PNG, the paths returned

Each function draws into the axes or figure given, or a new one, and returns it.
"""
import os

from agridem._modules import require
from agridem.results import BODY_TERMS, PARTICLE_TERMS

np = require("numpy")
matplotlib = require("matplotlib", "agridem.plots")
if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")  # no screen: draw into files
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

# Axis labels and the factor from the SI column to the plotted unit.
_LABELS = {
    "displacement_m": ("displacement (mm)", 1e3),
    "deflection_pct": ("deflection (% of the diameter)", 1.0),
    "time_s": ("time (ms)", 1e3),
    "force_N": ("force (N)", 1.0),
    "cutting_force_N": ("cutting force (N)", 1.0),
    "particle_kinetic_J": ("particle kinetic energy (J)", 1.0),
}


def _axes(ax, figsize):
    if ax is not None:
        return ax
    _, ax = plt.subplots(figsize=figsize)
    return ax


def curve(result, ax=None):
    """The test's main curve (the CSV's first column against its second): force against
    displacement with the study's 6th-degree polynomial trend line (bending), force against
    deflection (compression), cutting force against time (cutting), particle kinetic energy
    against time (other runs). Without a curve file: nothing drawn but a note."""
    ax = _axes(ax, (7, 4.5))
    data = result.curve
    ax.set_title(f"{result.name} ({result.status})")
    if data is None or len(data) == 0 or len(data.columns) < 2:
        ax.text(0.5, 0.5, "no main curve (the run wrote no curve CSV)", ha="center", transform=ax.transAxes)
        return ax
    xname, yname = data.columns[0], data.columns[1]
    xlabel, xscale = _LABELS.get(xname, (xname, 1.0))
    ylabel, yscale = _LABELS.get(yname, (yname, 1.0))
    x, y = data[xname].to_numpy() * xscale, data[yname].to_numpy() * yscale
    ax.plot(x, y, lw=1.0, label="simulation")
    if xname == "displacement_m" and len(x) > 7:
        # The study's trend line: a 6th-degree polynomial fitted to force against displacement.
        ax.plot(x, np.polyval(np.polyfit(x, y, 6), x), "--", lw=1.2, label="6th-degree polynomial trend")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def _plot_terms(ax, ledger, terms, t_ms):
    drawn = 0
    for term in terms:
        column = f"{term}_J"
        if column in ledger and np.any(ledger[column].to_numpy()):
            ax.plot(t_ms, ledger[column], lw=1.0, label=term)
            drawn += 1
    if drawn:
        ax.legend(fontsize=7, ncol=2)
    else:
        ax.text(0.5, 0.5, "all zero", ha="center", va="center", transform=ax.transAxes)
    ax.set_ylabel("energy (J)")
    ax.grid(True, alpha=0.3)


def energy(result, fig=None):
    """The energy ledger on three panels sharing the time axis: the machine bodies' terms and
    the total (a flywheel's hundreds of joules), the particle-side terms on an axis of their
    own (kinetic, potential and strain energy of the particles, contacts and bonds,
    dissipation, the walls' work: a cut's fraction of a joule, which on the first axis would
    lie on zero), and the residual."""
    if fig is None:
        fig = plt.figure(figsize=(8, 8.5))
    axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [2, 3, 1]})
    ledger = result.ledger
    t_ms = ledger["time_s"].to_numpy() * 1e3
    _plot_terms(axes[0], ledger, BODY_TERMS, t_ms)
    axes[0].set_title(f"{result.name}: energy ledger ({result.status})\nmachine bodies and total")
    _plot_terms(axes[1], ledger, PARTICLE_TERMS, t_ms)
    axes[1].set_title("particles, contacts, bonds and the walls' work on them", fontsize=9)
    residual = ledger["residual_J"] if "residual_J" in ledger else np.zeros_like(t_ms)
    axes[2].plot(t_ms, residual, color="k", lw=1.0)
    axes[2].set_ylabel("residual (J)")
    axes[2].set_xlabel("time (ms)")
    axes[2].grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def bonds(result, ax=None):
    """Bonds broken over time."""
    ax = _axes(ax, (7, 4))
    series = result.series
    broken = series["bonds_broken"] if "bonds_broken" in series else np.zeros(len(series))
    ax.step(series["time_s"] * 1e3, broken, where="post")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("bonds broken")
    ax.set_title(f"{result.name}: {len(result.bonds)} bonds")
    ax.grid(True, alpha=0.3)
    return ax


_AXES = {"x": 0, "y": 1, "z": 2}


def _plane_of(points):
    """The two axes along which `points` spread most, e.g. "xz" for an upright stalk."""
    if len(points) == 0:
        return "xz"
    extent = np.ptp(points, axis=0)
    first, second = sorted(np.argsort(extent)[-2:])
    return "xyz"[first] + "xyz"[second]


def frame(result, index=-1, plane=None, ax=None, whole=False):
    """One frame seen along the third axis of `plane` ("xz", "xy", "yz"; default: the two axes
    along which the spheres spread most): the spheres as circles of their radius coloured by
    particle type, intact bonds as grey lines between particle centres, broken ones red, and
    each machine body's triangles, all projected on the plane; lengths in mm. The view is the
    spheres and half their extent around them (a flywheel arm is metres long beside a stalk a
    few centimetres wide); whole=True shows everything."""
    ax = _axes(ax, (7, 7))
    f = result.frames[index]
    spheres = result.spheres
    if not len(spheres) or "/frames/sphere_position" not in result.file:  # output.particles: false
        spheres = spheres.iloc[:0]
    position = f.sphere_position if len(spheres) else np.zeros((0, 3))
    plane = plane or _plane_of(position)
    if len(plane) != 2 or any(c not in _AXES for c in plane) or plane[0] == plane[1]:
        raise ValueError(f"plane = {plane!r}: must be two different axes of x, y, z (e.g. 'xz')")
    i, j = _AXES[plane[0]], _AXES[plane[1]]
    handles = []
    for name in result.bodies:
        v = f.body_vertices(name) * 1e3
        tri = result.bodies[name].triangles
        if len(tri):
            ax.add_collection(PolyCollection(v[tri][:, :, [i, j]], facecolor="0.6", edgecolor="0.4", alpha=0.25,
                                             lw=0.3))
    if len(spheres):
        types = spheres["type"].to_numpy()
        colours = plt.get_cmap("Set2")  # no red: broken bonds are red
        circles = [Circle((p[i], p[j]), r) for p, r in zip(position * 1e3, spheres["radius_m"] * 1e3)]
        ax.add_collection(PatchCollection(circles, facecolors=[colours(t % 8) for t in types], alpha=0.7,
                                          lw=0.2, edgecolor="k"))
        names = dict(zip(result.particles["type"], result.particles["type_name"]))
        handles = [Circle((0, 0), 1, facecolor=colours(t % 8), alpha=0.7, label=names.get(t) or f"type {t}")
                   for t in sorted(set(types.tolist()))]
    if len(result.bonds) and "/frames/bond_intact" in result.file and "/frames/particle_position" in result.file:
        centres = f.position * 1e3
        ends = result.bonds[["end_a", "end_b"]].to_numpy()
        segments = centres[ends][:, :, [i, j]]
        intact = f.bond_intact
        ax.add_collection(LineCollection(segments[intact], colors="0.3", lw=0.4, zorder=3))
        ax.add_collection(LineCollection(segments[~intact], colors="r", lw=0.9, zorder=4,
                                         label=f"broken bonds ({int(np.sum(~intact))})"))
    broken = [c for c in ax.collections if c.get_label().startswith("broken")]
    if handles or broken:
        ax.legend(handles=handles + broken, fontsize=7, loc="upper right")
    ax.autoscale_view()
    if len(spheres) and not whole:
        low, high = position.min(axis=0) * 1e3, position.max(axis=0) * 1e3
        margin = 0.5 * max(float(np.max(high - low)), 1e3 * float(spheres["radius_m"].max()))
        ax.set_xlim(low[i] - margin, high[i] + margin)
        ax.set_ylim(low[j] - margin, high[j] + margin)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{plane[0]} (mm)")
    ax.set_ylabel(f"{plane[1]} (mm)")
    ax.set_title(f"{result.name}: frame {f.index} of {len(result.frames)}, t = {f.time * 1e3:.3g} ms")
    return ax


def save_all(result, folder, dpi=120):
    """Writes <name>_curve.png (when the run wrote a curve), <name>_energy.png,
    <name>_bonds.png and <name>_frame.png (the last frame, when there is one) into `folder`;
    returns their paths."""
    os.makedirs(folder, exist_ok=True)
    written = []

    def save(figure, suffix):
        path = os.path.join(folder, f"{result.name}_{suffix}.png")
        figure.tight_layout()
        figure.savefig(path, dpi=dpi)
        plt.close(figure)
        written.append(path)

    if result.curve is not None and len(result.curve) > 0:
        save(curve(result).figure, "curve")
    save(energy(result), "energy")
    save(bonds(result).figure, "bonds")
    if len(result.frames) > 0:
        save(frame(result).figure, "frame")
    return written
