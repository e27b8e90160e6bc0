# One elastic sphere strikes a steel floor (the tray's) head-on: the peak contact force is
# Hertz's, F_max = 4/3 E* sqrt(R) d_max^(3/2) with d_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5)
# (docs/verification.md, "The closed forms"), so a study that varies the speed, the density or the modulus
# knows every case's answer. No gravity and no damping (restitution 1), so nothing else acts.
# The base of studies/hertz_impact_sweep.yaml and hertz_impact_calibrate.yaml (docs/studies.md).
name: hertz_impact
description: a sphere strikes a steel floor; the peak force is Hertz's closed form

materials:
  ball: {density: 1200 kg/m^3, youngs_modulus: 25 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}

contact:
  particle_geometry: {restitution: 1, friction: 0, rolling_friction: 0}

templates:
  ball: {type: sphere, radius: 2.5 mm, material: ball}

specimen:
  type: particles
  particles:
    # 0.05 mm above the floor (z = 0), moving down.
    - {template: ball, position: [0, 0, 2.55 mm], velocity: [0, 0, -1 m/s]}

parts:
  floor: {mesh: ../scenarios/meshes/tray.stl, unit: mm, material: steel, motion: static}

solver:
  time_step: auto
  duration: 0.6 ms          # the approach (0.1 ms at 0.5 m/s) and the contact (0.27 ms at 0.5 m/s)
  gravity: [0, 0, 0]

output:
  interval: 0.1 ms
  bonds: false

test:
  # The floor's load cell: the force the sphere presses it down with, along +z.
  kind: bending
  part: floor
  direction: [0, 0, 1]
