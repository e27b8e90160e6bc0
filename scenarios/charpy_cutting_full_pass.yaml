# The Charpy cut of charpy_cutting.yaml run as the study's test: "a full pass of the blade".
# The study gives no end for its force-time record; here the run ends when the wedge's full
# thickness (test.blade_depth, 18.66 mm behind the edge) is test.full_pass_margin past the
# stalk's far side (x = D/2 = 12.4 mm from its axis): the edge at 31.56 mm, about 14.1 ms in.
# docs/validation.md §1, "Work by phase in the run". Everything else comes from charpy_cutting.yaml.
#     agridem run scenarios/charpy_cutting_full_pass.yaml
name: charpy_cutting_full_pass
include: charpy_cutting.yaml

solver:
  # A cap, not the end: the full pass ends the run first (14.0 ms in the free swing, a little
  # later as the cut slows the arm). The cap is what the rig allows: past the bottom of the
  # swing the blade's back end dips towards the gripper's jaws, 0.58 mm from them at 14.5 ms
  # of the free swing and 0.41 mm at 15 ms, below the set-up check's 0.5 mm
  # (tests/apps/rig_clearance_test.cpp).
  duration: 14.5 ms

test:
  end: full_pass
  # Choice: the full thickness just past the outline. A wider margin (a sphere radius, 2.58 mm,
  # would clear the last bark sphere pushed ahead) does not fit the rig: the run would need
  # 15 ms, and the swing comes within 0.5 mm of the gripper before that (above).
  full_pass_margin: 0.5 mm
