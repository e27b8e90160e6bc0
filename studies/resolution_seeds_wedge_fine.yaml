# The spread of layouts (specimen.layout_seed) of the cut with the study's 30° wedge at r/3 (0.86 mm), the
# finest radius of the blades' comparison of docs/validation.md §4 (the coarser three radii are
# in resolution_seeds_wedge.yaml; 8 layouts, seed 0: the rings as laid).
#   agridem sweep studies/resolution_seeds_wedge_fine.yaml -o results/resolution_seeds_wedge_fine --jobs 2
#   /usr/bin/python3 tools/resolution_table.py results/resolution_seeds_wedge_fine
scenario: resolution_charpy.yaml
vary:
  specimen.sphere_radius: [0.85874 mm]
  specimen.layout_seed: [0, 1, 2, 3, 4, 5, 6, 7]
design: {kind: grid}
