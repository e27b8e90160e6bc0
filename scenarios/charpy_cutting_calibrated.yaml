# The Charpy cut of scenarios/charpy_cutting.yaml with the calibrated set of
# scenarios/maize_internode_calibrated.yaml instead of the tables as read (docs/validation.md,
# "A calibrated set"): the rig, the solver and the test as in charpy_cutting.yaml.
#   agridem run scenarios/charpy_cutting_calibrated.yaml
name: charpy_cutting_calibrated
include: [charpy_cutting.yaml, maize_internode_calibrated.yaml]
