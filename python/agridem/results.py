"""Reading an agridem result folder (the layout of docs/output.md) into numpy and pandas.

    r = agridem.load("results/charpy_cutting")
    r.summary["cutting_work_trapezoid_J"]      # summary.json as a dict
    r.series[["time_s", "cutting_force_N"]]    # time series, SI units in the column names
    r.frames[-1].position                      # (N, 3) particle centres at the last frame, m
    r.ledger.plot(x="time_s", y="residual_J")  # the energy ledger as a table
    r.bodies["arm"].series["velocity_x_m_s"]   # a machine body's states over time

The time series and the ledger are read when first asked for; a frame's arrays are read from
the HDF5 file only when used, so a long run's frames need not fit in memory. Units SI, world
frame, quaternions (w, x, y, z), as in the file.
"""
import collections.abc
import json
import os
import warnings

from agridem._modules import require

np = require("numpy")
h5py = require("h5py")
pd = require("pandas")

# The layout this reader knows (root attribute schema_version of the HDF5 file).
SCHEMA_VERSION = 1

# The ledger's terms in the order of docs/output.md (all in J; coupling/energy_ledger.h).
ENERGY_TERMS = (
    "particle_kinetic_translational", "particle_kinetic_rotational", "particle_potential",
    "contact_normal_strain", "contact_tangential_strain", "bond_strain",
    "dissipated_normal_damping", "dissipated_tangential_damping", "dissipated_friction",
    "dissipated_rolling_friction", "dissipated_bond_damping", "lost_bond_breakage", "carried_out_of_domain",
    "work_by_walls", "body_kinetic", "body_potential", "drive_work", "contact_law_energy", "total", "residual",
)
# Terms of the machine bodies and the sums that contain them: in a Charpy cut the flywheel's
# ~200 J, two orders of magnitude above every particle-side term.
BODY_TERMS = ("body_kinetic", "body_potential", "drive_work", "total")
# Terms of the particles, their contacts and bonds, and the walls' work on them.
PARTICLE_TERMS = tuple(t for t in ENERGY_TERMS if t not in BODY_TERMS and t != "residual")

# Per-body time series: dataset -> (column prefix, component names, unit suffix).
_BODY_SERIES = (
    ("position", "position", "xyz", "_m"),
    ("orientation", "orientation", "wxyz", ""),
    ("velocity", "velocity", "xyz", "_m_s"),
    ("angular_velocity", "angular_velocity", "xyz", "_rad_s"),
    ("force", "force", "xyz", "_N"),
    ("torque", "torque", "xyz", "_N_m"),
    ("drive_displacement", "drive_displacement", "xyz", "_m"),
)


class ResultError(Exception):
    """The path is not an agridem result, or the result cannot be read."""


class IncompleteResultWarning(UserWarning):
    """The result's run is still going or died: what is loaded is what the file holds."""


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _find_h5(path):
    """(folder, HDF5 file) of a result folder or of the HDF5 file itself."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise ResultError(f"{path}: no such file or folder")
    if os.path.isfile(path):
        if not path.endswith(".h5"):
            raise ResultError(f"{path}: not an agridem result: give the result folder or its .h5 file")
        return os.path.dirname(os.path.abspath(path)), path
    # checkpoint.h5 is the run's state for `agridem resume` (docs/output.md), not its result.
    names = sorted(n for n in os.listdir(path)
                   if n.endswith(".h5") and n != "checkpoint.h5" and os.path.isfile(os.path.join(path, n)))
    if len(names) == 1:
        return path, os.path.join(path, names[0])
    if len(names) > 1:
        raise ResultError(f"{path}: {len(names)} .h5 files ({', '.join(names)}): a result folder holds one; "
                          f"give the file")
    temporary = sorted(n for n in os.listdir(path) if n.endswith(".h5.tmp"))
    if temporary:
        raise ResultError(f"{path}: only {temporary[0]}: a run is setting up its result file here, or was "
                          f"killed before the file was whole (docs/output.md, \"Temporary names\")")
    raise ResultError(f"{path}: not an agridem result: no .h5 file (a result folder holds <name>.h5, "
                      f"<name>.xdmf, <name>_curve.csv and summary.json; docs/output.md)")


def _lock_owner(folder):
    """(pid, alive) of the run that holds the folder's lock file, or None when there is none."""
    lock = os.path.join(folder, ".agridem.lock")
    try:
        with open(lock) as f:
            pid = int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    try:
        os.kill(pid, 0)
        alive = True
    except ProcessLookupError:
        alive = False
    except PermissionError:  # a process of another user: it exists
        alive = True
    return pid, alive


def _vector_columns(prefix, components, unit):
    return [f"{prefix}_{c}{unit}" for c in components]


class Body:
    """One machine body: its mesh in the part frame and its states over time."""

    def __init__(self, result, name):
        self._result = result
        self.name = name
        group = result.file[f"/bodies/{name}"]
        self.motion = _text(group.attrs.get("motion", ""))  # static, kinematic or dynamic
        self.vertices = group["vertices"][()]               # (V, 3), part frame, m
        self.triangles = group["triangles"][()]             # (K, 3), vertex indices
        self._series = None

    @property
    def series(self):
        """DataFrame, one row per time-series row: time_s, position_{x,y,z}_m (part frame
        origin), orientation_{w,x,y,z} (part frame -> world), velocity_{x,y,z}_m_s (centre of
        mass), angular_velocity_{x,y,z}_rad_s, force_{x,y,z}_N and torque_{x,y,z}_N_m (of the
        particles on the body, about its centre of mass), drive_displacement_{x,y,z}_m."""
        if self._series is None:
            rows = self._result._series_rows
            group = self._result.file[f"/series/bodies/{self.name}"]
            columns = {"time_s": self._result._time}
            for dataset, prefix, components, unit in _BODY_SERIES:
                if dataset not in group:
                    continue
                values = group[dataset][:rows]
                for i, column in enumerate(_vector_columns(prefix, components, unit)):
                    columns[column] = values[:, i]
            self._series = pd.DataFrame(columns)
        return self._series

    def vertices_at(self, frame):
        """(V, 3) mesh vertices in the world at a frame (a Frame or its index), m."""
        index = frame.index if isinstance(frame, Frame) else int(frame)
        return self._result.frames[index].body_vertices(self.name)

    def __repr__(self):
        return f"<agridem.Body {self.name!r} ({self.motion}, {len(self.vertices)} vertices)>"


class Frame:
    """The particle, bond and mesh states at one frame. Arrays are read when first used."""

    def __init__(self, result, index):
        self._result = result
        self.index = index
        self.time = float(result.frames.time[index])  # s
        self._cache = {}

    def _read(self, dataset, what):
        if dataset not in self._cache:
            file = self._result.file
            if dataset not in file:
                raise ResultError(f"{self._result.path}: no {dataset}: this result has no {what} in its frames "
                                  f"(docs/scenarios.md, output.particles and output.bonds)")
            self._cache[dataset] = file[dataset][self.index]
        return self._cache[dataset]

    # Per particle (N rows, in the order of result.particles).
    @property
    def position(self):
        """(N, 3) particle centres of mass, m."""
        return self._read("/frames/particle_position", "particle states")

    @property
    def orientation(self):
        """(N, 4) particle orientations (w, x, y, z), body frame -> world."""
        return self._read("/frames/particle_orientation", "particle states")

    @property
    def velocity(self):
        """(N, 3) particle velocities, m/s."""
        return self._read("/frames/particle_velocity", "particle states")

    @property
    def angular_velocity(self):
        """(N, 3) particle angular velocities, rad/s."""
        return self._read("/frames/particle_angular_velocity", "particle states")

    @property
    def active(self):
        """(N,) True for a particle in the run, False once taken out of the domain (it rests where
        it left). All True for a result written before the domain existed."""
        if "/frames/particle_active" not in self._result.file:
            self._read("/frames/particle_position", "particle states")  # no particle states at all
            return np.ones(len(self._result.particles), dtype=bool)
        return self._read("/frames/particle_active", "particle states").astype(bool)

    @property
    def ids(self):
        """(N,) stable particle ids."""
        return self._result.particles["id"].to_numpy()

    @property
    def radius(self):
        """(N,) bounding radii about the centres of mass, m."""
        return self._result.particles["radius_m"].to_numpy()

    # Per sphere (S rows; a clump particle has several).
    @property
    def sphere_position(self):
        """(S, 3) sphere centres, m."""
        return self._read("/frames/sphere_position", "particle states")

    # Per bond (B rows, in the order of result.bonds).
    @property
    def bond_intact(self):
        """(B,) True where the bond is intact."""
        return self._read("/frames/bond_intact", "bond states").astype(bool)

    @property
    def bond_break_time(self):
        """(B,) time each bond broke, s; NaN while intact."""
        return self._read("/frames/bond_break_time", "bond states")

    @property
    def bond_break_mode(self):
        """(B,) 0 intact, 1 tension, 2 compression, 3 shear, 4 removed with its particle (the domain)."""
        return self._read("/frames/bond_break_mode", "bond states")

    def body_vertices(self, name):
        """(V, 3) vertices of body `name`'s mesh in the world, m."""
        if name not in self._result.bodies:
            raise ResultError(f"{self._result.path}: no body {name!r} (bodies: {', '.join(self._result.bodies)})")
        return self._read(f"/frames/bodies/{name}", f"mesh of {name}")

    @property
    def particles(self):
        """DataFrame, one row per particle: id, type, type_name, radius_m, x_m, y_m, z_m,
        vx_m_s, vy_m_s, vz_m_s, wx_rad_s, wy_rad_s, wz_rad_s."""
        table = self._result.particles.copy()
        for i, c in enumerate("xyz"):
            table[f"{c}_m"] = self.position[:, i]
        for i, c in enumerate("xyz"):
            table[f"v{c}_m_s"] = self.velocity[:, i]
        for i, c in enumerate("xyz"):
            table[f"w{c}_rad_s"] = self.angular_velocity[:, i]
        return table

    def __repr__(self):
        return f"<agridem.Frame {self.index} at t = {self.time:g} s>"


class Frames(collections.abc.Sequence):
    """The frames in time order: len(frames), frames[i] (negative and slices too), iteration,
    frames.time (s), frames.at_time(t)."""

    def __init__(self, result):
        self._result = result
        file = result.file
        self.time = file["/frames/time"][()] if "/frames/time" in file else np.zeros(0)
        # A file of a run that died holds as many frames in every dataset as at its last flush;
        # the shortest one bounds what can be read.
        counts = [len(self.time)]
        if "/frames" in file:
            file["/frames"].visititems(lambda _, item: counts.append(item.shape[0])
                                       if isinstance(item, h5py.Dataset) else None)
        self.time = self.time[:min(counts)]

    def __len__(self):
        return len(self.time)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        i = int(index)
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(f"frame {index} of {len(self)}")
        return Frame(self._result, i)

    def at_time(self, t):
        """The frame whose time is nearest to t (s)."""
        if len(self) == 0:
            raise ResultError(f"{self._result.path}: no frames")
        return self[int(np.argmin(np.abs(self.time - t)))]

    def stack(self, dataset):
        """One frame dataset for all frames at once, e.g. stack("particle_position") -> (F, N, 3)."""
        path = f"/frames/{dataset}"
        if path not in self._result.file:
            raise ResultError(f"{self._result.path}: no {path} in this result")
        return self._result.file[path][:len(self)]

    def trajectory(self, particle):
        """DataFrame of one particle over the frames (`particle`: its row in result.particles):
        time_s, x_m, y_m, z_m (centre of mass), vx_m_s, vy_m_s, vz_m_s. Reads that particle's
        rows only."""
        file = self._result.file
        count = len(self._result.particles)
        if not -count <= particle < count:
            raise IndexError(f"particle {particle} of {count}")
        particle %= count
        columns = {"time_s": self.time}
        for dataset, names in (("particle_position", ("x_m", "y_m", "z_m")),
                               ("particle_velocity", ("vx_m_s", "vy_m_s", "vz_m_s"))):
            path = f"/frames/{dataset}"
            if path not in file:
                raise ResultError(f"{self._result.path}: no {path}: this result has no particle states in its "
                                  f"frames (docs/scenarios.md, output.particles)")
            values = file[path][:len(self), particle, :]
            columns.update({name: values[:, i] for i, name in enumerate(names)})
        return pd.DataFrame(columns)

    def __repr__(self):
        span = f", t = {self.time[0]:g} .. {self.time[-1]:g} s" if len(self) else ""
        return f"<agridem.Frames: {len(self)}{span}>"


class Result:
    """An agridem result folder. Use load(); close() (or `with`) releases the HDF5 file."""

    def __init__(self, path, warn=True):
        self.folder, self.path = _find_h5(path)
        try:
            self.file = h5py.File(self.path, "r", locking=False)
        except OSError as e:
            raise ResultError(f"{self.path}: HDF5 cannot open it ({e}); a run killed while it flushed the file "
                              f"can leave one that does not open (docs/output.md)") from e
        attrs = self.file.attrs
        if "schema_version" not in attrs or "/series/time" not in self.file:
            self.file.close()
            raise ResultError(f"{self.path}: not an agridem result file (no schema_version attribute or "
                              f"/series/time; docs/output.md)")
        self.schema_version = int(attrs["schema_version"])
        if self.schema_version != SCHEMA_VERSION:
            warnings.warn(f"{self.path}: schema_version {self.schema_version}; this reader knows "
                          f"{SCHEMA_VERSION} (docs/output.md): some fields may be missing or misread")
        self.name = _text(attrs.get("scenario_name", os.path.splitext(os.path.basename(self.path))[0]))
        self._file_status = _text(attrs.get("status", ""))
        self.summary = self._read_summary()
        self.status = str(self.summary.get("status", self._file_status))
        # Every /series dataset has the same rows at a flush; the shortest bounds what is read.
        rows = [self.file["/series/time"].shape[0]]
        self.file["/series"].visititems(lambda _, item: rows.append(item.shape[0])
                                        if isinstance(item, h5py.Dataset) else None)
        self._series_rows = min(rows)
        self._time = self.file["/series/time"][:self._series_rows]
        self._series = self._ledger = self._curve = None
        self._particles = self._spheres = self._bonds = None
        self.frames = Frames(self)
        self.bodies = {name: Body(self, name) for name in self._body_names()}
        self.complete = bool(self.summary) and self._file_status != "running"
        if warn and not self.complete:
            warnings.warn(self.incomplete_reason(), IncompleteResultWarning, stacklevel=3)

    def _read_summary(self):
        path = os.path.join(self.folder, "summary.json")
        if not os.path.exists(path):
            return {}
        try:
            with open(path) as f:
                summary = json.load(f)
        except (OSError, ValueError) as e:
            raise ResultError(f"{path}: not readable as JSON: {e}") from e
        if not isinstance(summary, dict):
            raise ResultError(f"{path}: not a JSON object")
        return summary

    def _body_names(self):
        if "/bodies" not in self.file:
            return []
        # HDF5 lists a group's members by name; the frames' XDMF keeps the scenario's order,
        # but the names are what the user knows the bodies by.
        return list(self.file["/bodies"].keys())

    def incomplete_reason(self):
        """Why the result is incomplete, in words ('' when it is complete)."""
        if self.complete:
            return ""
        end = f"t = {self._time[-1]:g} s" if len(self._time) else "no rows yet"
        held = f"{self._series_rows} time-series rows ({end}) and {len(self.frames)} frames"
        owner = _lock_owner(self.folder)
        if self._file_status == "running" and owner and owner[1]:
            return (f"{self.folder}: the run (pid {owner[0]}) is still writing this result: loaded the state of "
                    f"its last flush, {held}; summary.json and the curve CSV come at its end")
        if self._file_status == "running":
            return (f"{self.folder}: the run that wrote this result did not finish (status 'running' in the file "
                    f"and no summary.json: killed, out of memory, or a second Ctrl-C; docs/output.md): loaded "
                    f"what the file holds, {held}")
        return (f"{self.folder}: no summary.json beside the result file (status '{self._file_status}'): loaded "
                f"the file, {held}")

    @property
    def running(self):
        """True while the file's status says 'running' (a run still going, or one that died)."""
        return self._file_status == "running"

    @property
    def time(self):
        """(T,) times of the time-series rows, s."""
        return self._time

    def _energy(self):
        group = self.file["/series/energy"] if "/series/energy" in self.file else {}
        names = [t for t in ENERGY_TERMS if t in group] + sorted(t for t in group if t not in ENERGY_TERMS)
        return {t: group[t][:self._series_rows] for t in names}

    @property
    def ledger(self):
        """DataFrame of the energy ledger, one row per time-series row: time_s and every term
        as <term>_J (stored terms now, dissipated and work terms accumulated; docs/energy.md),
        total_J and residual_J (energy the numerics created, > 0, or lost, < 0)."""
        if self._ledger is None:
            columns = {"time_s": self._time}
            columns.update({f"{t}_J": v for t, v in self._energy().items()})
            self._ledger = pd.DataFrame(columns)
        return self._ledger

    @property
    def series(self):
        """DataFrame of the time series: time_s, steps, bonds_broken, the main curve's columns
        (when the curve CSV has a row for each row, e.g. cutting_force_N, force_N,
        displacement_m) and the ledger's terms as <term>_J."""
        if self._series is None:
            columns = {"time_s": self._time}
            for name in ("steps", "bonds_broken"):
                path = f"/series/{name}"
                if path in self.file:
                    columns[name] = self.file[path][:self._series_rows]
            curve = self.curve
            if curve is not None and len(curve) == self._series_rows:
                for c in curve.columns:
                    if c not in columns:
                        columns[c] = curve[c].to_numpy()
            columns.update({f"{t}_J": v for t, v in self._energy().items()})
            self._series = pd.DataFrame(columns)
        return self._series

    @property
    def curve_path(self):
        return os.path.join(self.folder, f"{self.name}_curve.csv")

    @property
    def curve(self):
        """DataFrame of the test's main curve (<name>_curve.csv; docs/output.md), or None when
        the run wrote none (it died, or is still going)."""
        if self._curve is None and os.path.exists(self.curve_path):
            self._curve = pd.read_csv(self.curve_path)
        return self._curve

    @property
    def particles(self):
        """DataFrame, one row per particle: id, type (template index), type_name, radius_m."""
        if self._particles is None:
            f = self.file
            types = f["/particles/type"][()] if "/particles/type" in f else np.zeros(0, dtype=int)
            names = [_text(n) for n in f["/particles/type_names"][()]] if "/particles/type_names" in f else []
            self._particles = pd.DataFrame({
                "id": f["/particles/id"][()] if "/particles/id" in f else np.zeros(0, dtype=np.int64),
                "type": types,
                "type_name": [names[t] if 0 <= t < len(names) else "" for t in types],
                "radius_m": f["/particles/radius"][()] if "/particles/radius" in f else np.zeros(0),
            })
        return self._particles

    @property
    def spheres(self):
        """DataFrame, one row per sphere: particle (index of the owner), type, radius_m."""
        if self._spheres is None:
            f = self.file
            self._spheres = pd.DataFrame({
                "particle": f["/particles/sphere_particle"][()],
                "type": f["/particles/sphere_type"][()],
                "radius_m": f["/particles/sphere_radius"][()],
            })
        return self._spheres

    @property
    def bonds(self):
        """DataFrame, one row per bond: end_a, end_b (particle indices), type, type_name."""
        if self._bonds is None:
            f = self.file
            ends = f["/bonds/ends"][()].reshape(-1, 2) if "/bonds/ends" in f else np.zeros((0, 2), dtype=int)
            types = f["/bonds/type"][()] if "/bonds/type" in f else np.zeros(0, dtype=int)
            names = [_text(n) for n in f["/bonds/type_names"][()]] if "/bonds/type_names" in f else []
            self._bonds = pd.DataFrame({
                "end_a": ends[:, 0], "end_b": ends[:, 1], "type": types,
                "type_name": [names[t] if 0 <= t < len(names) else "" for t in types],
            })
        return self._bonds

    @property
    def scenario(self):
        """{file name: text} of every scenario file the run read, the main file first."""
        f = self.file
        if "/scenario/files" not in f:
            return {}
        return dict(zip((_text(n) for n in f["/scenario/files"][()]), (_text(t) for t in f["/scenario/texts"][()])))

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return (f"<agridem.Result {self.name!r} ({self.status}): {self._series_rows} rows, {len(self.frames)} "
                f"frames, {len(self.particles)} particles, bodies {', '.join(self.bodies) or 'none'}>")


def load(path, warn=True):
    """The result in `path`: a result folder (what `agridem run` printed) or its .h5 file.

    Raises ResultError for a path that is not a result. A result whose run is still going or
    died loads what its file holds and warns (IncompleteResultWarning) unless warn=False;
    result.complete and result.incomplete_reason() say the same."""
    return Result(path, warn=warn)
