# Three-point bending (x100) of scenarios/three_point_bending.yaml with the calibrated set of
# scenarios/maize_internode_calibrated.yaml instead of the tables as read (docs/validation.md,
# "A calibrated set"): the rig, the solver and the test as in three_point_bending.yaml.
#   agridem run scenarios/three_point_bending_calibrated.yaml
name: three_point_bending_calibrated
include: [three_point_bending.yaml, maize_internode_calibrated.yaml]
