"""agridem.load() on a real short Charpy cut: every view of the result against the other files
of the folder (summary.json, the curve CSV) and against relations the physics fixes (the
ledger's sums, the definition of the cutting force, a body's pose and its mesh in the world)."""
import csv
import math
import os

import numpy as np
import pytest

import agridem
from conftest import CUT_DURATION_S, CUT_FRAME_INTERVAL_S, CUT_SERIES_INTERVAL_S

# The parts of scenarios/charpy_cutting.yaml and their motion.
CUT_BODIES = {"gripper": "static", "fixing_unit": "static", "arm": "dynamic"}
# The summary writes 10 significant digits (apps/output_files.cpp), the CSV too.
DIGITS = 1e-9


@pytest.fixture(scope="module")
def cut(cut_folder):
    with agridem.load(cut_folder) as result:
        yield result


def read_csv(path):
    """The curve CSV with the standard library, apart from pandas."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


def test_summary_is_summary_json(cut, cut_folder):
    import json
    with open(os.path.join(cut_folder, "summary.json")) as f:
        assert cut.summary == json.load(f)
    assert cut.status == "completed"
    assert cut.complete and not cut.running
    assert cut.incomplete_reason() == ""
    assert cut.name == "charpy_cutting"
    assert cut.schema_version == agridem.SCHEMA_VERSION


def test_series_columns_carry_their_units(cut):
    columns = list(cut.series.columns)
    assert columns[:4] == ["time_s", "steps", "bonds_broken", "cutting_force_N"]
    assert columns[4:] == [f"{t}_J" for t in agridem.ENERGY_TERMS]
    for c in columns:
        assert c in ("steps", "bonds_broken") or c.endswith(("_s", "_N", "_J")), c


def test_series_rows_follow_the_output_interval(cut):
    t = cut.series["time_s"].to_numpy()
    dt = cut.summary["time_step_s"]
    # A row at the first step past each interval: rows are series_interval apart within a step.
    assert len(t) == round(CUT_DURATION_S / CUT_SERIES_INTERVAL_S) + 1
    assert t[0] == 0.0
    assert np.all(np.abs(np.diff(t) - CUT_SERIES_INTERVAL_S) <= dt)


def test_series_ends_where_the_summary_says(cut):
    last = cut.series.iloc[-1]
    assert last["steps"] == cut.summary["steps"]
    assert last["bonds_broken"] == cut.summary["bonds_broken"]
    assert last["time_s"] == pytest.approx(cut.summary["simulated_time_s"], rel=DIGITS)
    assert cut.summary["bonds_broken"] > 0  # the blade has cut into the stalk: the test sees a cut


def test_cutting_force_is_the_csv_curve_and_the_arm_load(cut):
    header, data = read_csv(cut.curve_path)
    assert header == ["time_s", "cutting_force_N"]
    assert list(cut.curve.columns) == header
    np.testing.assert_array_equal(cut.series["cutting_force_N"].to_numpy(), data[:, 1])
    np.testing.assert_allclose(cut.series["time_s"].to_numpy(), data[:, 0], rtol=DIGITS, atol=0)
    # docs/output.md: force = -(force of the particles on test.part) . test.direction, with
    # part arm and direction +x; the CSV rounds to 10 digits.
    force = cut.series["cutting_force_N"].to_numpy()
    arm_x = cut.bodies["arm"].series["force_x_N"].to_numpy()
    np.testing.assert_allclose(force, -arm_x, rtol=DIGITS, atol=1e-9 * np.max(np.abs(force)))
    # The summary's peak is over every DEM step, the rows sample some of them.
    peak = cut.summary["peak_cutting_force_N"]
    assert force.max() <= peak * (1 + DIGITS)
    assert force.max() > 0.5 * peak


def test_ledger_sums_and_residual(cut):
    ledger = cut.ledger
    assert list(ledger.columns) == ["time_s"] + [f"{t}_J" for t in agridem.ENERGY_TERMS]
    np.testing.assert_array_equal(ledger["time_s"], cut.series["time_s"])
    # coupling/energy_ledger.h: total = the particles' stored and dissipated terms + the
    # bodies' kinetic and potential energy (the walls' work is an exchange, listed only; the
    # contact law's energy is an input, docs/energy.md).
    listed = ("work_by_walls", "contact_law_energy")
    parts = [f"{t}_J" for t in agridem.PARTICLE_TERMS if t not in listed] + ["body_kinetic_J", "body_potential_J"]
    total = ledger["total_J"].to_numpy()
    np.testing.assert_allclose(ledger[parts].sum(axis=1).to_numpy(), total, rtol=1e-12, atol=1e-12 * np.max(np.abs(total)))
    # residual = change of the total - work of the drives (no wall is unbound in this rig) - the
    # energy the contact law made.
    drive = ledger["drive_work_J"].to_numpy()
    law = ledger["contact_law_energy_J"].to_numpy()
    expected = (total - total[0]) - (drive - drive[0]) - (law - law[0])
    np.testing.assert_allclose(ledger["residual_J"].to_numpy(), expected, rtol=0, atol=1e-12 * np.max(np.abs(total)))
    assert ledger["residual_J"].iloc[0] == 0.0


def test_flywheel_loss_is_the_arm_energy_drop(cut):
    energy = (cut.ledger["body_kinetic_J"] + cut.ledger["body_potential_J"]).to_numpy()
    assert energy[0] - energy[-1] == pytest.approx(cut.summary["flywheel_energy_loss_J"], rel=1e-8)
    # The flywheel carries its 204 J (scenario comment): the body terms dwarf the particles'.
    assert cut.ledger["body_kinetic_J"].iloc[0] == pytest.approx(204.4, rel=0.01)


def test_frames_follow_the_frame_interval(cut):
    frames = cut.frames
    assert len(frames) == round(CUT_DURATION_S / CUT_FRAME_INTERVAL_S) + 1
    assert np.all(np.abs(np.diff(frames.time) - CUT_FRAME_INTERVAL_S) <= cut.summary["time_step_s"])
    assert np.all(np.isin(frames.time, cut.series["time_s"].to_numpy()))  # each frame is a row's state
    assert [f.index for f in frames] == list(range(len(frames)))
    assert frames[-1].index == len(frames) - 1
    assert [f.index for f in frames[1:3]] == [1, 2]
    assert frames.at_time(0.00104).index == 2
    with pytest.raises(IndexError):
        frames[len(frames)]


def test_frame_arrays(cut):
    n, b = cut.summary["particle_count"], cut.summary["bond_count"]
    first, last = cut.frames[0], cut.frames[-1]
    assert first.time == 0.0
    assert last.time == pytest.approx(cut.summary["simulated_time_s"], rel=DIGITS)
    for name in ("position", "velocity", "angular_velocity"):
        assert getattr(last, name).shape == (n, 3)
    assert last.orientation.shape == (n, 4)
    np.testing.assert_allclose(np.linalg.norm(last.orientation, axis=1), 1.0, atol=1e-12)
    assert len(set(last.ids.tolist())) == n
    assert np.all(last.radius > 0)
    assert last.sphere_position.shape == (len(cut.spheres), 3)
    assert last.bond_intact.shape == (b,) and len(cut.bonds) == b
    assert np.all(first.bond_intact)
    assert np.sum(~last.bond_intact) == cut.summary["bonds_broken"]
    broken = ~last.bond_intact
    assert np.all(np.isnan(last.bond_break_time[~broken]))
    assert np.all((last.bond_break_time[broken] > 0) & (last.bond_break_time[broken] <= last.time))
    assert np.all(np.isin(last.bond_break_mode[broken], [1, 2, 3]))
    # The domain took nobody out of the default cut: the flags and the summary's count agree.
    assert last.active.shape == (n,)
    assert np.sum(~last.active) == cut.summary["particles_removed"] == 0
    # The stalk at rest at t = 0: D 24.8 mm and L 120.63 mm about the z axis, centred at
    # z = -45.3 mm (scenarios/charpy_cutting.yaml, maize_internode.yaml), the spheres inside.
    p, r = first.sphere_position, cut.spheres["radius_m"].to_numpy()
    low, high = -0.0453 - 0.12063 / 2, -0.0453 + 0.12063 / 2
    assert np.all(np.hypot(p[:, 0], p[:, 1]) + r <= 0.0124 + 1e-9)
    assert np.all(p[:, 2] - r >= low - 1e-9) and np.all(p[:, 2] + r <= high + 1e-9)
    assert np.all(first.velocity == 0.0)
    table = last.particles
    assert len(table) == n
    np.testing.assert_array_equal(table[["x_m", "y_m", "z_m"]].to_numpy(), last.position)


def test_trajectory_of_a_particle(cut):
    # The particle that moved most by the last frame (the blade pushed it), over every frame.
    moved = np.linalg.norm(cut.frames[-1].position - cut.frames[0].position, axis=1)
    k = int(np.argmax(moved))
    path = cut.frames.trajectory(k)
    assert list(path.columns) == ["time_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s"]
    np.testing.assert_array_equal(path["time_s"], cut.frames.time)
    for f in cut.frames:
        np.testing.assert_array_equal(path.loc[f.index, ["x_m", "y_m", "z_m"]].to_numpy(float), f.position[k])
        np.testing.assert_array_equal(path.loc[f.index, ["vx_m_s", "vy_m_s", "vz_m_s"]].to_numpy(float),
                                      f.velocity[k])
    assert moved[k] > 1e-4  # the cut moved it by more than 0.1 mm: the rows differ
    with pytest.raises(IndexError):
        cut.frames.trajectory(len(cut.particles))


def test_bodies_of_the_scenario(cut):
    assert {name: body.motion for name, body in cut.bodies.items()} == CUT_BODIES
    for body in cut.bodies.values():
        assert body.vertices.shape[1] == 3 and body.triangles.shape[1] == 3
        assert body.triangles.min() >= 0 and body.triangles.max() < len(body.vertices)
        assert len(body.series) == len(cut.series)
    arm = cut.bodies["arm"].series
    # The hinge turns about -y at 3.47 m/s at the striker radius 815 mm (the scenario's hinge).
    assert -arm["angular_velocity_y_rad_s"].iloc[0] * 0.815 == pytest.approx(3.47, rel=0.01)
    assert cut.summary["impact_speed_m_s"] == pytest.approx(3.47, rel=0.01)


def rotate(q, v):
    """Vectors v (n, 3) turned by the unit quaternion q = (w, x, y, z)."""
    w, u = q[0], np.asarray(q[1:])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_body_mesh_in_the_world_is_its_pose(cut):
    # Frame vertices (world) = orientation (part -> world) applied to the part-frame vertices,
    # plus the position of the part frame's origin, at the frame's row.
    arm = cut.bodies["arm"]
    for frame in (cut.frames[0], cut.frames[-1]):
        row = arm.series[arm.series["time_s"] == frame.time].iloc[0]
        q = row[["orientation_w", "orientation_x", "orientation_y", "orientation_z"]].to_numpy(float)
        origin = row[["position_x_m", "position_y_m", "position_z_m"]].to_numpy(float)
        np.testing.assert_allclose(arm.vertices_at(frame), rotate(q, arm.vertices) + origin, rtol=0, atol=1e-9)
    # The arm turned between the two frames: the check above saw two poses.
    assert not np.allclose(arm.vertices_at(0), arm.vertices_at(-1), atol=1e-4)


def test_scenario_files_as_read(cut):
    files = list(cut.scenario)
    assert files[0].endswith("charpy_cutting.yaml") and files[1].endswith("maize_internode.yaml")
    assert "kind: cutting" in cut.scenario[files[0]]


def test_bending_curve_joins_the_series(bending_folder):
    with agridem.load(bending_folder) as bend:
        assert bend.status == "completed (step limit)"
        assert list(bend.curve.columns) == ["displacement_m", "force_N"]
        header, data = read_csv(bend.curve_path)
        np.testing.assert_array_equal(bend.series["force_N"].to_numpy(), data[:, 1])
        np.testing.assert_array_equal(bend.series["displacement_m"].to_numpy(), data[:, 0])
        # The tool moves down at a constant speed: its travel grows with time.
        assert np.all(np.diff(bend.series["displacement_m"].to_numpy()) > 0)
        assert math.isclose(bend.series["steps"].iloc[-1], 2000)
        assert {"tool"} <= set(bend.bodies)
