# A calibrated set (docs/validation.md §5, "A calibrated set"): the bark bonds' strength factor of
# scenarios/maize_internode_calibrated.yaml (bonds.strength_scale.factor, one factor on the
# three strengths of bark_axial and bark_tangential) fitted to the study's measured cutting
# work, 17.57 J (mean of 5 cuts), on the Charpy cut of scenarios/charpy_cutting_calibrated.yaml
# (10 ms, the edge 5 mm past the stalk; pith axial strengths x 0.01) at r = 0.85874 mm by the
# tissue rule (a replicate key of one value; the shipped set is fitted at 0.644 mm, where the
# cut has converged: studies/calibrate_cut_converged.yaml). One factor for one figure: the fit is determined; why the bark: docs/validation.md.
# Every evaluation is the mean of 4 particle layouts (replicates: specimen.layout_seed 0-3):
# at this radius one layout's cut is up to 10 % from the mean. The start, 5.345, is the secant
# through the layouts' means of two factors: 5.03 (the fit at 1.72 mm) gave 15.87 J at 0.86 mm,
# 5.5 gave 18.41 J (docs/validation.md §5); the bounds 1 (the tables as read) to 20.
#   agridem calibrate studies/calibrate_cut.yaml -o results/calibrate_cut --jobs 2
scenario: ../scenarios/charpy_cutting_calibrated.yaml
vary:
  bonds.strength_scale.factor: {from: 1, to: 20, scale: log, start: 5.345}
replicates:
  specimen.sphere_radius: [0.85874 mm]
  specimen.layout_seed: [0, 1, 2, 3]
targets:
  cutting_work_trapezoid_J: {value: 17.57 J, weight: 1}
calibrate: {algorithm: bobyqa, start_samples: 0, max_evaluations: 6, tolerance: 0.01}
