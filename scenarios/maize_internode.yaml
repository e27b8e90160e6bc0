# The first internode of a mature maize stalk and its bonded-particle model: the study's
# Tables 1-6 in one place (docs/model.md §1-5), included by the three test scenarios.
# Values as in the study; choices of this model are marked "choice".

materials:
  # Table 2: particle materials (E = 2 G (1 + nu) is computed from the shear modulus).
  bark:  {density: 2650 kg/m^3, shear_modulus: 1.0e8 Pa, poisson: 0.25}
  pith:  {density: 2650 kg/m^3, shear_modulus: 1.0e6 Pa, poisson: 0.25}
  # Machine parts, choice (model.md §4): steel.
  steel: {density: 7850 kg/m^3, youngs_modulus: 2.1e11 Pa, poisson: 0.3}

contact:
  # Table 3: Hertz-Mindlin (no slip), both particle-particle and particle-geometry.
  particle_particle: {restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
  particle_geometry: {restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
  attractive_normal_force: true

specimen:
  # Table 1: the internode (moisture content 64.67 %, circular section).
  type: internode
  diameter: 24.80 mm
  length: 120.63 mm
  real_mass: 42.52 g
  # Table 2: one sphere radius for every sphere; bark P1/P2 are two-sphere clumps.
  sphere_radius: 2.57623 mm
  clump_spacing: 2.57623 mm      # choice: centre spacing of a clump's two spheres = r
  bark_columns: 0                # choice: as many as fit around the ring (12 for this D and r)
  layer_pitch: 0 mm              # choice: 0 = 2 r, touching layers
  gap_tolerance: 0.2             # choice: spheres within 0.2 r of touching are bonded
  target_mass: 0 g               # 0: keep the density of Table 2 (the summary reports the mass)
  seed: 0

bonds:
  model: timoshenko              # Brown, Chen & Ooi (2014); "parallel" for EDEM's parallel bond

bond_types:
  # Tables 4-6: Timoshenko-beam bonds, by the particle types of their ends (model.md §5).
  # damping: fraction of critical damping per degree of freedom (choice, docs/model.md §5).
  bark_axial:      {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 7.5 MPa,
                    tension_strength: 10.0 MPa, shear_strength: 5.0 MPa, damping: 0.5, radius_multiplier: 1.0}
  bark_tangential: {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 3.75 MPa,
                    tension_strength: 5.0 MPa, shear_strength: 2.5 MPa, damping: 0.5, radius_multiplier: 1.0}
  pith_axial:      {youngs_modulus: 1.0e7 Pa, poisson: 0.15, compression_strength: 20 MPa,
                    tension_strength: 30 MPa, shear_strength: 15 MPa, damping: 0.5, radius_multiplier: 1.0}
  pith_tangential: {youngs_modulus: 1.0e6 Pa, poisson: 0.15, compression_strength: 10 kPa,
                    tension_strength: 1.0 MPa, shear_strength: 0.5 MPa, damping: 0.5, radius_multiplier: 0.5}
  pith_to_bark:    {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 13 MPa,
                    tension_strength: 20 MPa, shear_strength: 10 MPa, damping: 0.5, radius_multiplier: 0.5}
