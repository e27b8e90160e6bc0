# The maize internode of scenarios/maize_internode.yaml (the study's Tables 1-6) with a
# calibrated set (docs/validation.md §5, "A calibrated set"): the same keys, and three changes,
# each marked "calibrated" below:
#   - the internode by the tissue rule at r = 0.644058 mm (1/4 of the study's radius: finer than
#     0.86 mm, the first radius at which the serrated plate and the study's wedge differ by more
#     than three spreads of the particle layouts, and where the calibrated cut has converged: the
#     layouts' mean at 0.515 mm is within 0.6 % of it; docs/validation.md §4-5);
#   - the pith axial strengths x 0.01 (a reading, not fitted: a strain at break of 3 % against
#     E = 10 MPa instead of Table 5's 300 %; docs/validation.md §1, "The pith, read five ways");
#   - the bark bonds' strengths (bark_axial, bark_tangential) x F, F fitted with agridem
#     calibrate to the study's measured cutting work, 17.57 J (cutting_work_trapezoid_J of
#     scenarios/charpy_cutting_calibrated.yaml, 10 ms), as the mean of the particle layouts
#     (specimen.layout_seed) 0-3:
#       agridem calibrate studies/calibrate_cut_converged.yaml -o results/calibrate_cut_converged --jobs 2
#     (studies/calibrate_cut.yaml: the same fit at 0.86 mm). One layout's cut lies up to 4 % from
#     that mean here (16.80-18.32 J).
# Included by scenarios/*_calibrated.yaml; a test scenario switches sets by the file it
# includes (maize_internode.yaml: the tables as read).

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
  sphere_radius: 0.644058 mm     # calibrated: 1/4 of Table 2's 2.57623 mm, laid by the tissue rule
  resolution_rule: tissue        # calibrated: the tissue's areas, EI, mass and strengths at any r (docs/specimen.md)
  clump_spacing: 0 mm            # choice: centre spacing of a clump's two spheres = r (0: r)
  bark_columns: 0                # choice: as many as fit around each ring
  layer_pitch: 0 mm              # choice: 0 = 2 r, touching layers
  gap_tolerance: 0.2             # choice: spheres within 0.2 r of touching are bonded
  target_mass: 0 g               # 0: keep the density of Table 2 (the summary reports the mass)
  seed: 0

bonds:
  model: timoshenko              # Brown, Chen & Ooi (2014); "parallel" for EDEM's parallel bond
  # calibrated: the bark bonds' three strengths times this factor (fitted over layouts 0-3, see the header).
  strength_scale: {factor: 5.529999999999999, types: [bark_axial, bark_tangential]}

bond_types:
  # Tables 4-6: Timoshenko-beam bonds, by the particle types of their ends (model.md §5).
  # damping: fraction of critical damping per degree of freedom (choice, docs/model.md §5).
  bark_axial:      {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 7.5 MPa,
                    tension_strength: 10.0 MPa, shear_strength: 5.0 MPa, damping: 0.5, radius_multiplier: 1.0}
  bark_tangential: {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 3.75 MPa,
                    tension_strength: 5.0 MPa, shear_strength: 2.5 MPa, damping: 0.5, radius_multiplier: 1.0}
  pith_axial:      {youngs_modulus: 1.0e7 Pa, poisson: 0.15, compression_strength: 20 MPa,
                    tension_strength: 30 MPa, shear_strength: 15 MPa, damping: 0.5, radius_multiplier: 1.0,
                    strength_scale: 0.01}   # calibrated (a reading): 0.2 / 0.3 / 0.15 MPa
  pith_tangential: {youngs_modulus: 1.0e6 Pa, poisson: 0.15, compression_strength: 10 kPa,
                    tension_strength: 1.0 MPa, shear_strength: 0.5 MPa, damping: 0.5, radius_multiplier: 0.5}
  pith_to_bark:    {youngs_modulus: 1.0e8 Pa, poisson: 0.15, compression_strength: 13 MPa,
                    tension_strength: 20 MPa, shear_strength: 10 MPa, damping: 0.5, radius_multiplier: 0.5}
