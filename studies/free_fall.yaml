# One sphere falls from rest under gravity, touching nothing: its kinetic energy is
# E(t) = 1/2 m (g t)^2 with m = rho 4/3 pi R^3, a curve known in closed form (test kind none:
# the curve CSV is time_s, particle_kinetic_J, wall_contacts). The base of the curve
# calibration in tests/apps/study_cli_test.cpp (docs/studies.md §6).
name: free_fall
description: a sphere falls from rest; its kinetic energy is 1/2 m (g t)^2

materials:
  ball: {density: 1200 kg/m^3, youngs_modulus: 25 MPa, poisson: 0.25}

templates:
  ball: {type: sphere, radius: 2.5 mm, material: ball}

specimen:
  type: particles
  particles:
    - {template: ball, position: [0, 0, 1 m]}

solver:
  time_step: 10 us          # well below 0.1 x the Hertz contact time the DEM checks (0.19 ms)
  duration: 40 ms
  gravity: [0, 0, -9.81 m/s^2]

output:
  interval: 20 ms
  series_interval: 0.5 ms     # a row every 50 steps: the measured times of the test are rows
