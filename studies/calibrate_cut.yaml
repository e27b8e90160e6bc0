# A calibrated set (docs/validation.md, "A calibrated set"): the bark bonds' strength factor of
# scenarios/maize_internode_calibrated.yaml (bonds.strength_scale.factor, one factor on the
# three strengths of bark_axial and bark_tangential) fitted to the study's measured cutting
# work, 17.57 J (mean of 5 cuts), on the Charpy cut of scenarios/charpy_cutting_calibrated.yaml
# (10 ms, the edge 5 mm past the stalk; r = 1.71749 mm by the tissue rule; pith axial strengths
# x 0.01). One factor for one figure: the fit is determined; why the bark: docs/validation.md.
# The start, 5, is where two runs by hand put it (x 4 on both bark types with the pith as read:
# 13.76 J; x 5 with the pith axial strengths x 0.01: 17.03 J); the bounds 1 (the tables as
# read) to 20.
#   agridem calibrate studies/calibrate_cut.yaml -o results/calibrate_cut --jobs 1
scenario: ../scenarios/charpy_cutting_calibrated.yaml
vary:
  bonds.strength_scale.factor: {from: 1, to: 20, scale: log, start: 5}
targets:
  cutting_work_trapezoid_J: {value: 17.57 J, weight: 1}
calibrate: {algorithm: bobyqa, start_samples: 0, max_evaluations: 6, tolerance: 0.01}
