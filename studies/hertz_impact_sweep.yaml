# A sweep whose every output is known in closed form (studies/hertz_impact.yaml): the peak
# force of a sphere striking a steel floor against its speed and its density.
#   agridem sweep studies/hertz_impact_sweep.yaml -o results/hertz_sweep
scenario: hertz_impact.yaml
vary:
  specimen.particles[0].velocity[2]: [-0.5 m/s, -1 m/s, -2 m/s]
  materials.ball.density: {from: 1000 kg/m^3, to: 4000 kg/m^3, scale: log}
design: {kind: grid, points: 3}
outputs: [peak_force_N, time_step_s, steps]
