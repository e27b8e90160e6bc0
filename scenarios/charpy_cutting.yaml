# Dynamic cutting of the maize internode on a Charpy-type flywheel pendulum (study §3 and §6,
# docs/model.md §7): the internode stands along z, held by a gripper below and a fixing unit
# above the cut plane z = 0; the blade on the flywheel arm strikes it at 3.47 m/s and cuts it
# through. Output: cutting force against time; cutting work by the study's method (area under
# force-time by the trapezoid rule times 3.47 m/s) and as the flywheel's energy loss.
# The README's default run:  agridem run scenarios/charpy_cutting.yaml
name: charpy_cutting
include: maize_internode.yaml

specimen:
  # Stalk along z from z = -105.6 to 15 mm, cut at z = 0. Choice: the top ends 15 mm above the
  # cut (the fixing unit holds z = 6 .. 15 mm of it); the flywheel disc passes 75 mm above the
  # cut plane, well clear of the stalk and of the fixing unit (top at 46 mm).
  center: [0, 0, -45.3 mm]
  axis: [0, 0, 1]

parts:
  # Rig frame (meshes/README.md): cut plane z = 0, blade towards +x at impact, hinge along y.
  # The rig's two gaps (docs/validation.md, "The rig's unknowns"). The study gives only "a
  # minimal gap" between the blade and the fixing unit and the gripper.
  gripper:
    # V-jaws, z -68 .. -8 mm: 3 mm below the blade's lower face (z = -5 mm). Not a knob: past
    # the bottom of the swing the blade tilts by its travel / 815 mm and its back end dips
    # towards the jaws; 3 mm keeps the set-up check's 0.5 mm clearance over the whole run.
    mesh: ../meshes/cutting_gripper.stl
    unit: mm
    material: steel
  fixing_unit:
    # V-block behind the stalk, z 6 .. 46 mm in its mesh: 1 mm above the blade's upper face
    # (z = 5 mm), the study's "minimal gap". The one knob of the rig: the gap is
    # 1 mm + position[2]; the study's constraint read as 0.5 .. 3 mm, position[2] in
    # [-0.5 mm, 2 mm] (docs/validation.md, "The rig's unknowns"), e.g.
    #   agridem run scenarios/charpy_cutting.yaml --set "parts.fixing_unit.position=[0, 0, 2 mm]"
    mesh: ../meshes/cutting_fixing_unit.stl
    unit: mm
    material: steel
    position: [0, 0, 0 mm]
  arm:
    # Flywheel arm with the blade (choice, meshes/README.md): steel, 59.60 kg, I_O = 22.55
    # kg m^2, striker radius 815 mm (the edge straight below the pivot, so it moves level at the
    # bottom of the swing); at 3.47 m/s it carries 204.4 J, 11x the study's cut.
    mesh: ../meshes/charpy_arm_with_blade.stl
    unit: mm
    material: steel
    position: [0, 0, 815 mm]                 # the pivot; hanging, the blade edge is on the stalk axis at z = 0
    motion: dynamic
    density: 7850 kg/m^3
    hinge:
      pivot: [0, 0, 815 mm]
      axis: [0, -1, 0]                       # positive rotation swings the blade towards +x
      initial_angle: -1.2 deg                # the edge starts 17.07 mm before the stalk axis
      impact_speed: 3.47 m/s                 # the study's speed at impact, at the striker radius
      striker_radius: 815 mm

solver:
  time_step: auto
  # Overlaps above 20 % of a radius are expected here: the pith (G = 1 MPa, Table 2) is
  # squeezed that far by a few newtons. Warn and go on (the summary counts such steps).
  large_overlap: warn
  duration: 10 ms                            # the edge is 5 mm past the stalk (docs/validation.md)

output:
  interval: 0.5 ms
  series_interval: 10 us

test:
  kind: cutting
  part: arm
  direction: [1, 0, 0]
  real_speed: 3.47 m/s
  # The work by phase (summary.json, docs/output.md): the blade edge in the arm's frame (the
  # mesh's frame: the pivot at the part's position, the edge 815 mm below it, meshes/README.md)
  # and the wedge's full thickness 18.66 mm behind the edge (10 mm at 30 deg included).
  edge: [0, 0, -815 mm]
  blade_depth: 18.66 mm
