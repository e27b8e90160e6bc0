# Side compression (x100) of scenarios/side_compression.yaml with the calibrated set of
# scenarios/maize_internode_calibrated.yaml instead of the tables as read (docs/validation.md,
# "A calibrated set"): the rig, the solver and the test as in side_compression.yaml.
#   agridem run scenarios/side_compression_calibrated.yaml
# 20 859 particles and 185 856 steps: about 33 min of one core (less with --threads 2); it gave
# 1479 N at 30 % and 18 373 N at 75 %, with no plateau before 30 %.
name: side_compression_calibrated
include: [side_compression.yaml, maize_internode_calibrated.yaml]
