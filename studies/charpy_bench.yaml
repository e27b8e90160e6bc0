# The cases of bench/study_bench.sh: four Charpy cuts, the scenario as it is (10 ms each), the
# same case four times so that every case costs the same.
scenario: ../scenarios/charpy_cutting.yaml
vary:
  solver.duration: [10 ms, 10 ms, 10 ms, 10 ms]
outputs: [peak_cutting_force_N, steps]
