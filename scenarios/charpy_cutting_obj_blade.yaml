# The Charpy cut of charpy_cutting.yaml with a blade drawn in CAD as a separate file, put on the
# arm by the scenario instead of a script that joins two meshes: the arm is made of two meshes
# (docs/scenarios.md, "Parts of several meshes"), the arm without its blade
# (meshes/charpy_arm.stl, mm) and meshes/example_blade_inch.obj, a single-piece blade in INCHES
# drawn in its own frame (tools/make_obj_blade.py): edge along the file's x at y = 3.5 in,
# z = 3/16 in, cutting towards the file's +y, origin at its lower back corner, 5/16 in thick
# with the edge off its mid-plane (bevels of 16.7 and 18.4 deg, 35.1 deg included).
# Everything else comes from charpy_cutting.yaml.
#     agridem run scenarios/charpy_cutting_obj_blade.yaml
name: charpy_cutting_obj_blade
include: charpy_cutting.yaml

parts:
  arm:
    # `meshes:` here replaces the `mesh:` of charpy_cutting.yaml (the arm with the study's
    # blade). Mass from the union with the part's density (7850 kg/m^3): 59.22 kg of arm and
    # 0.325 kg of blade, 59.54 kg (the study's blade on the same arm: 59.60 kg).
    meshes:
      - mesh: ../meshes/charpy_arm.stl       # pivot at the origin, hanging along -z (meshes/README.md)
        unit: mm
      - mesh: ../meshes/example_blade_inch.obj
        unit: in
        # -90 deg about z: the file's +y (cutting direction) becomes the arm's +x, its edge
        # (the file's x) the arm's -y. Applied to the file's origin, before the position.
        rotation: {axis: [0, 0, 1], angle: -90 deg}
        # The edge's middle, (1.25, 3.5, 3/16) in in the file, turned to (88.9, -31.75,
        # 4.7625) mm, goes where the study's edge is: (0, 0, -815) mm, straight below the
        # pivot at the striker radius. The blade spans x -88.9 .. 0 mm (1.1 mm in front of the
        # holder's face at x = -90: one rigid body, the pieces need not touch), y +-31.75 mm,
        # z -819.76 .. -811.83 mm: in the rig (pivot at z = 815 mm) -4.76 .. 3.18 mm, 3.2 mm
        # above the gripper and 2.8 mm below the fixing unit.
        position: [-88.9 mm, 31.75 mm, -819.7625 mm]

test:
  # The edge's middle is placed where the study's edge is, so test.edge of charpy_cutting.yaml
  # stays ([0, 0, -815 mm]). Full thickness (5/16 in) 5/8 in behind the edge, where the lower
  # bevel ends (the upper one ends 3/8 in behind it): 15.875 mm.
  blade_depth: 15.875 mm
