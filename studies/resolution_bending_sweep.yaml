# Convergence with the sphere radius: three-point bending, bounded at 20 mm of tool travel (the
# peak is near 12 mm), at the study's radius and at 2/3, 1/2 and 1/3 of it (docs/validation.md
# §4).
#   agridem sweep studies/resolution_bending_sweep.yaml -o results/resolution_bending --jobs 2
#   /usr/bin/python3 tools/resolution_table.py results/resolution_bending
scenario: resolution_bending.yaml
vary:
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm, 1.28812 mm, 0.85874 mm]
design: {kind: grid}
