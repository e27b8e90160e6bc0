# The pith read five ways (docs/validation.md §1), reading (d): the strengths of the two pith
# bond types (Table 5) a thousand times smaller than written (kPa where the table says Pa);
# the moduli, the bark's and the pith-to-bark bonds' values as read. Pith axial: 20 / 30 / 15
# kPa (compression / tension / shear), a strain at break of 0.3 % against E = 10 MPa; pith
# tangential: 10 Pa / 1 kPa / 500 Pa. The Charpy cut (10 ms) at the study's r and at 2/3 of it.
#   agridem sweep studies/pith_readings_d.yaml -o results/pith_readings_d --jobs 2
scenario: resolution_charpy.yaml
vary:
  bond_types.pith_axial.compression_strength: [20 kPa]
  bond_types.pith_axial.tension_strength: [30 kPa]
  bond_types.pith_axial.shear_strength: [15 kPa]
  bond_types.pith_tangential.compression_strength: [10 Pa]
  bond_types.pith_tangential.tension_strength: [1 kPa]
  bond_types.pith_tangential.shear_strength: [500 Pa]
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm]
design: {kind: grid}
