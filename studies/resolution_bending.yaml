# The convergence study's base (docs/validation.md §4): three-point bending, bounded at 20 mm of
# tool travel (the peak is near 12 mm), with the internode built by the tissue rule
# (docs/specimen.md, "Any resolution") so that the varied specimen.sphere_radius keeps the
# tissue's areas, EI, mass and strengths. clump_spacing 0: r at every radius (the study's
# 2.57623 mm at its own radius).
include: ../scenarios/three_point_bending.yaml
specimen:
  resolution_rule: tissue
  clump_spacing: 0 mm
solver:
  stop: {part: tool, displacement: 20 mm}   # bounded: past the peak near 12 mm, not to 50 mm
