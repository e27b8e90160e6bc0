# The pith read five ways (docs/validation.md §1, "The pith, read five ways"), reading (a):
# Table 5 as docs/model.md §5 reads it (Timoshenko bonds, E a modulus, strengths as stresses in
# Pa, pith axial radius multiplier 1.0): the Charpy cut (10 ms) at the study's r and at 2/3 of
# it, the internode by the tissue rule (studies/resolution_charpy.yaml).
#   agridem sweep studies/pith_readings_a.yaml -o results/pith_readings_a --jobs 2
#   python3 tools/validation_stats.py cut results/pith_readings_a/cases/*
scenario: resolution_charpy.yaml
vary:
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm]
design: {kind: grid}
