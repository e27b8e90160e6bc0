# Side compression of the maize internode (study §3, docs/model.md §7): the internode lies
# between two flat jaws; the upper jaw moves down at 100 mm/min to 75 % deflection of the
# diameter (18.6 mm). Output: force against deflection in % of the diameter.
#
# SPEED-UP: at the real 100 mm/min the test lasts 11.2 s of simulated time. This scenario
# runs the jaw 100 times faster (solver.loading_speedup: 100, 0.17 m/s); the summary reports
# the factor and the largest ratio of particle kinetic to strain energy. The real rate:
#     agridem run scenarios/side_compression.yaml --real-rate
name: side_compression
include: maize_internode.yaml

specimen:
  center: [0, 0, 0]              # stalk along x, lying on the lower jaw
  axis: [1, 0, 0]

parts:
  lower_jaw:
    mesh: ../meshes/press_jaw.stl           # 150 x 60 x 10 mm plate, origin at its lower face
    unit: mm
    material: steel
    position: [0, 0, -22.4 mm]               # upper face on the stalk's lowest line
  upper_jaw:
    mesh: ../meshes/press_jaw.stl
    unit: mm
    material: steel
    position: [0, 0, 12.9 mm]                # lower face 0.5 mm above the stalk's top line
    motion: kinematic
    velocity: [0, 0, -100 mm/min]            # the study's rate, times solver.loading_speedup

solver:
  time_step: auto
  # Overlaps above 20 % of a radius are expected here: the pith (G = 1 MPa, Table 2) is
  # squeezed that far by a few newtons. Warn and go on (the summary counts such steps).
  large_overlap: warn
  stop: {part: upper_jaw, displacement: 19.1 mm}   # 0.5 mm gap + 75 % of 24.8 mm
  loading_speedup: 100
  # The crushed stalk spreads and pieces slide off the jaws' edges (docs/validation.md §3); past
  # the domain they are taken out and counted (summary: particles_removed). Up to 60 % may go
  # before the run calls it a runaway: the force comes from what stays between the jaws.
  max_removed_fraction: 0.6

output:
  interval: 5 ms
  series_interval: 0.1 ms

test:
  kind: compression
  part: upper_jaw
  direction: [0, 0, -1]
  real_speed: 100 mm/min
