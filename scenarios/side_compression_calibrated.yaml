# Side compression (x100) of scenarios/side_compression.yaml with the calibrated set of
# scenarios/maize_internode_calibrated.yaml instead of the tables as read (docs/validation.md,
# "A calibrated set"): the rig, the solver and the test as in side_compression.yaml.
#   agridem run scenarios/side_compression_calibrated.yaml
name: side_compression_calibrated
include: [side_compression.yaml, maize_internode_calibrated.yaml]
