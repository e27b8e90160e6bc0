# Three-point bending (x100) of scenarios/three_point_bending.yaml with the calibrated set of
# scenarios/maize_internode_calibrated.yaml instead of the tables as read (docs/validation.md,
# "A calibrated set"): the rig, the solver and the test as in three_point_bending.yaml.
#   agridem run scenarios/three_point_bending_calibrated.yaml
# 20 859 particles and 243 267 steps: about 28 min of one core (less with --threads 2); it gave a
# straight rise (R^2 0.99), a peak of 328 N and a near-constant 282-312 N to 35 mm of travel.
name: three_point_bending_calibrated
include: [three_point_bending.yaml, maize_internode_calibrated.yaml]
