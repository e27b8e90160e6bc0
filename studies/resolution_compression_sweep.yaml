# Convergence with the sphere radius: side compression to 75 % (the scenario's own stop), at the
# study's radius and at 2/3, 1/2 and 1/3 of it (docs/validation.md §4).
#   agridem sweep studies/resolution_compression_sweep.yaml -o results/resolution_compression --jobs 2
#   /usr/bin/python3 tools/resolution_table.py results/resolution_compression
scenario: resolution_compression.yaml
vary:
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm, 1.28812 mm, 0.85874 mm]
design: {kind: grid}
