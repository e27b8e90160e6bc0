# The 20 degree wedge's cut (scenarios/charpy_cutting_wedge20.yaml) with the internode built by
# the tissue rule, as studies/resolution_charpy.yaml for the study's wedge: the base of the
# blades' comparison (docs/validation.md §4).
include: ../scenarios/charpy_cutting_wedge20.yaml
specimen:
  resolution_rule: tissue
  clump_spacing: 0 mm
