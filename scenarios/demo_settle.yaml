# Demo: 288 spheres fall into an open steel tray and settle (0.6 s of simulated time; they
# are at rest after about 0.3 s).
# The README's first command:  agridem run scenarios/demo_settle.yaml
# Units: any value may carry a unit (docs/scenarios.md); bare numbers are SI.
name: demo_settle
description: a lattice of spheres dropped into a tray, for a first run and the smoke test

materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}

contact:
  particle_particle: {restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
  particle_geometry: {restitution: 0.5, friction: 0.3, rolling_friction: 0.01}

templates:
  sphere: {type: sphere, radius: 2.5 mm, material: grain}

specimen:
  type: lattice
  template: sphere
  origin: [-16.5 mm, -16.5 mm, 10 mm]   # centre of the first sphere
  count: [6, 6, 8]
  spacing: 6.6 mm
  jitter: 0.05                           # random offset, fraction of the spacing
  seed: 7

parts:
  tray:
    mesh: meshes/tray.stl                # 80 x 80 mm floor, 40 mm walls, open top
    unit: mm
    material: steel
    motion: static

solver:
  time_step: auto
  duration: 0.6 s

output:
  interval: 20 ms
