# The pith read five ways (docs/validation.md §1), reading (c): EDEM's parallel bond
# (bonds.model: parallel, docs/bonds.md "Law 2") for every bond type, with Table 5's "E" of the
# two pith types read as the normal stiffness per unit area k_n (N/m^3), and a shear stiffness
# per unit area k_s = k_n / (2 (1 + nu)) = 0.4348 k_n (nu = 0.15: the ratio G/E that the
# parallel law's default k_s = G/L has against k_n = E/L). Tables 4 and 6 (bark, pith to bark)
# keep the parallel law's default, k_n = E/L, k_s = G/L. Strengths as read.
#   agridem sweep studies/pith_readings_c.yaml -o results/pith_readings_c --jobs 2
scenario: resolution_charpy.yaml
vary:
  bonds.model: [parallel]
  bond_types.pith_axial.normal_stiffness_per_area: [1.0e7 N/m^3]
  bond_types.pith_axial.shear_stiffness_per_area: [4.3478e6 N/m^3]
  bond_types.pith_tangential.normal_stiffness_per_area: [1.0e6 N/m^3]
  bond_types.pith_tangential.shear_stiffness_per_area: [4.3478e5 N/m^3]
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm]
design: {kind: grid}
