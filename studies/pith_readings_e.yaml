# The pith read five ways (docs/validation.md §1), reading (e): the pith tangential compression
# strength at 75 % of its tension strength (0.75 MPa instead of Table 5's 10 kPa), the ratio of
# every other bond type (bark 75 %, pith axial 67 %, pith to bark 65 %). The rest as read. The
# Charpy cut (10 ms) at the study's r and at 2/3 of it.
#   agridem sweep studies/pith_readings_e.yaml -o results/pith_readings_e --jobs 2
scenario: resolution_charpy.yaml
vary:
  bond_types.pith_tangential.compression_strength: [0.75 MPa]
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm]
design: {kind: grid}
