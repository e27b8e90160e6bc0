# A calibration with a known answer (studies/hertz_impact.yaml): the density at which the
# sphere striking the floor at 1 m/s gives a peak force of 1.42324 N is 1500 kg/m^3 by Hertz's
# closed form (F_max grows as the mass to the power 3/5; docs/studies.md works it out). The
# search starts at 2500 kg/m^3, without a global start.
#   agridem calibrate studies/hertz_impact_calibrate.yaml -o results/hertz_calibrate
scenario: hertz_impact.yaml
vary:
  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3, scale: log, start: 2500 kg/m^3}
targets:
  peak_force_N: {value: 1.4232358 N, weight: 1}
calibrate: {algorithm: bobyqa, start_samples: 0, max_evaluations: 30, tolerance: 1e-4}
