# The spread of layouts (specimen.layout_seed) of the cut with the 20 degree wedge
# (scenarios/charpy_cutting_wedge20.yaml) at three radii, for the blades' comparison of
# docs/validation.md §4 (seed 0: the rings as laid; 8 layouts each).
#   agridem sweep studies/resolution_seeds_wedge20.yaml -o results/resolution_seeds_wedge20 \
#     --jobs 2
#   /usr/bin/python3 tools/resolution_table.py results/resolution_seeds_wedge20
scenario: resolution_charpy_wedge20.yaml
vary:
  specimen.sphere_radius: [2.57623 mm, 1.71749 mm, 1.28812 mm]
  specimen.layout_seed: [0, 1, 2, 3, 4, 5, 6, 7]
design: {kind: grid}
