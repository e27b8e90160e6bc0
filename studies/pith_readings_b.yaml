# The pith read five ways (docs/validation.md §1), reading (b): the pith axial bonds with the
# radius multiplier 0.5 of the other pith bonds (pith tangential, pith to bark) instead of
# Table 5's 1.0. The rest as read. The Charpy cut (10 ms) at the study's r and at 2/3 of it.
#   agridem sweep studies/pith_readings_b.yaml -o results/pith_readings_b --jobs 2
scenario: resolution_charpy.yaml
vary:
  bond_types.pith_axial.radius_multiplier: [0.5]
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm]
design: {kind: grid}
