# Three-point bending of the maize internode (study §3, docs/model.md §7): the internode lies
# on two supports 100 mm apart (choice), the bending tool presses it at mid-span at
# 200 mm/min to 50 mm. Output: force against tool displacement.
#
# SPEED-UP: at the real 200 mm/min the test lasts 15 s of simulated time. This scenario runs
# the tool 100 times faster (solver.loading_speedup: 100, 0.33 m/s); the summary reports the
# factor and the largest ratio of particle kinetic to strain energy, which shows whether the
# result stayed quasi-static. The real rate is one option away:
#     agridem run scenarios/three_point_bending.yaml --real-rate
name: three_point_bending
include: maize_internode.yaml

specimen:
  center: [0, 0, 0]              # stalk along x, centred between the supports
  axis: [1, 0, 0]

parts:
  # Rig frame (meshes/README.md): stalk along x, supports and tool along y, load along -z.
  support_left:
    mesh: ../meshes/bending_support.stl    # cylinder R 10 mm, 60 mm long along y
    unit: mm
    material: steel
    position: [-50 mm, 0, -22.4 mm]          # top of the cylinder on the stalk's lowest line
  support_right:
    mesh: ../meshes/bending_support.stl
    unit: mm
    material: steel
    position: [50 mm, 0, -22.4 mm]
  tool:
    mesh: ../meshes/bending_tool.stl        # origin at the lowest point of its R 10 mm nose
    unit: mm
    material: steel
    position: [0, 0, 12.9 mm]                # 0.5 mm above the stalk's top line
    motion: kinematic
    velocity: [0, 0, -200 mm/min]            # the study's rate, times solver.loading_speedup
  catch_floor:
    # A tray that catches what falls off the supports (broken-off particles would otherwise
    # fall for ever). The plate's top is 80 mm below the stalk's axis: 47.6 mm under the
    # supports' lowest point, and 17.6 mm under the stalk's lowest line when the tool has gone
    # its 50 mm (the top line at 12.9 - 50 = -37.1 mm, the diameter 24.8 mm below it): it
    # touches neither. Its 100 mm rim, at x = +-240 mm and y = +-190 mm, stops the pieces that
    # snap away sideways.
    mesh: ../meshes/bending_floor.stl       # plate 500 x 400 x 10 mm with a rim, origin at the plate's top
    unit: mm
    material: steel
    position: [0, 0, -80 mm]

solver:
  time_step: auto
  # Overlaps above 20 % of a radius are expected here: the pith (G = 1 MPa, Table 2) is
  # squeezed that far by a few newtons. Warn and go on (the summary counts such steps).
  large_overlap: warn
  stop: {part: tool, displacement: 50 mm}
  loading_speedup: 100

output:
  interval: 5 ms
  series_interval: 0.1 ms

test:
  kind: bending
  part: tool
  direction: [0, 0, -1]
  real_speed: 200 mm/min
