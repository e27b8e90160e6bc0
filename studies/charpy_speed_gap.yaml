# The worked example of docs/studies.md: cutting work on the Charpy rig against the blade's
# impact speed and the gap between the blade and the fixing unit (1, 2 and 3 mm).
#   agridem sweep studies/charpy_speed_gap.yaml -o results/charpy_speed_gap
scenario: charpy_gap.yaml
vary:
  parts.arm.hinge.impact_speed: [2.5 m/s, 3.47 m/s, 4.5 m/s]
  parts.fixing_unit.position[2]: [0 mm, 1 mm, 2 mm]
design: {kind: grid}
outputs: [cutting_work_trapezoid_J, flywheel_energy_loss_J, peak_cutting_force_N, bonds_broken]
