# The convergence study's base (docs/validation.md §4): the Charpy cut (10 ms, the edge 5 mm
# past the stalk), with the internode built by the tissue rule (docs/specimen.md, "Any
# resolution") so that the varied specimen.sphere_radius keeps the tissue's areas, EI, mass and
# strengths. clump_spacing 0: r at every radius (the study's 2.57623 mm at its own radius).
include: ../scenarios/charpy_cutting.yaml
specimen:
  resolution_rule: tissue
  clump_spacing: 0 mm
