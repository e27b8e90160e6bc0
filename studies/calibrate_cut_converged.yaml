# The calibrated set's bark factor refitted at the radius where the calibrated cut has converged
# (docs/validation.md §5): r/4 = 0.644058 mm, where the layouts' mean (16.49 J with the factor
# 5.345 fitted at 0.86 mm) is within 0.6 % of r/5's (16.58 J; studies/calibrated_cut_finer.yaml).
# As studies/calibrate_cut.yaml, each evaluation the mean of layouts 0-3; the radius is a
# replicate key of one value. The start, 5.53, is 5.345 raised by the missing 1.08 J over the
# slope of the work in the factor at 0.86 mm (5.8 J per unit, from 5.03 and 5.345).
#   agridem calibrate studies/calibrate_cut_converged.yaml -o results/calibrate_cut_converged --jobs 2
scenario: ../scenarios/charpy_cutting_calibrated.yaml
vary:
  bonds.strength_scale.factor: {from: 1, to: 20, scale: log, start: 5.53}
replicates:
  specimen.sphere_radius: [0.644058 mm]
  specimen.layout_seed: [0, 1, 2, 3]
targets:
  cutting_work_trapezoid_J: {value: 17.57 J, weight: 1}
calibrate: {algorithm: bobyqa, start_samples: 0, max_evaluations: 4, tolerance: 0.01}
