# The Charpy cut of charpy_cutting.yaml with another cutter: the study's 30 degree wedge blade
# (10 mm thick) swapped for a serrated flat plate, 4 mm thick, six triangular teeth of 10 mm
# pitch and 4 mm depth (meshes/charpy_blade_serrated.stl, mounted on the same arm in
# meshes/charpy_arm_with_serrated_blade.stl, tooth tips where the wedge's edge was: the striker
# radius stays 815 mm). Everything else comes from charpy_cutting.yaml. Walk-through:
# docs/new-cutter.md.
#     agridem run scenarios/charpy_cutting_serrated.yaml
name: charpy_cutting_serrated
include: charpy_cutting.yaml

parts:
  # Only the arm changes. The rig stays as it is: the plate's faces are at z = +-2 mm, so the
  # gaps to the gripper (z <= -8 mm) and the fixing unit (z >= 6 mm) are 6 mm and 4 mm instead
  # of the wedge's 3 mm and 1 mm (docs/new-cutter.md).
  arm:
    mesh: ../meshes/charpy_arm_with_serrated_blade.stl

test:
  # The tooth tips are where the wedge's edge was, so test.edge of charpy_cutting.yaml stays
  # ([0, 0, -815 mm]). The plate is 4 mm thick right from the tips; what passes the stalk's
  # far side after them is the teeth: the plate is whole across its width from the gullets'
  # roots, 4 mm (the tooth depth) behind the tips (meshes/README.md).
  blade_depth: 4 mm
