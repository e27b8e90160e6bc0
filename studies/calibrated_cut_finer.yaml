# Whether the calibrated cut has converged (docs/validation.md §5): the calibrated set's cut
# (scenarios/charpy_cutting_calibrated.yaml, fitted at r = 0.85874 mm over layouts 0-3 by
# studies/calibrate_cut.yaml) at r/4 = 0.644058 mm and r/5 = 0.515246 mm, the same four layouts;
# the 0.86 mm figures are the calibration's own cases.
#   agridem sweep studies/calibrated_cut_finer.yaml -o results/calibrated_cut_finer --jobs 2
scenario: ../scenarios/charpy_cutting_calibrated.yaml
vary:
  specimen.sphere_radius: [0.644058 mm, 0.515246 mm]
  specimen.layout_seed: [0, 1, 2, 3]
design: {kind: grid}
outputs: [cutting_work_trapezoid_J, cutting_work_crossing_J, cutting_work_wedge_passing_J, flywheel_energy_loss_J,
          blade_work_J, peak_cutting_force_N, energy_residual_relative, particle_count, steps, bonds_broken]
