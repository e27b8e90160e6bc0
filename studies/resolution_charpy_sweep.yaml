# Convergence with the sphere radius: the Charpy cut (10 ms, the edge 5 mm past the stalk), at
# the study's radius and at 2/3, 1/2 and 1/3 of it (docs/validation.md §4).
#   agridem sweep studies/resolution_charpy_sweep.yaml -o results/resolution_charpy --jobs 2
#   /usr/bin/python3 tools/resolution_table.py results/resolution_charpy
scenario: resolution_charpy.yaml
vary:
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm, 1.28812 mm, 0.85874 mm]
design: {kind: grid}
