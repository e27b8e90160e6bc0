# The Charpy cut of charpy_cutting.yaml with a keener wedge: 20 degrees included instead of the
# study's 30, the same 10 mm thickness, width, depth and edge line, so the full thickness is
# reached 28.36 mm behind the edge instead of 18.66 mm (meshes/charpy_arm_with_blade_wedge20.stl,
# the arm with this wedge in the study's blade's place: the striker radius stays 815 mm; steel,
# 59.57 kg, I_O = 22.53 kg m^2 about the hinge, 204.3 J at 3.47 m/s). The third blade of the
# blades' comparison (docs/validation.md §4). Everything else comes from charpy_cutting.yaml.
#     agridem run scenarios/charpy_cutting_wedge20.yaml
name: charpy_cutting_wedge20
include: charpy_cutting.yaml

parts:
  # Only the arm changes. The rig stays as it is: the wedge's faces reach z = +-5 mm as the
  # study's do (3 mm to the gripper, 1 mm to the fixing unit, the study's minimal gap), only
  # later behind the edge; tests/apps/rig_clearance_test.cpp checks the swing's clearances.
  arm:
    mesh: ../meshes/charpy_arm_with_blade_wedge20.stl
