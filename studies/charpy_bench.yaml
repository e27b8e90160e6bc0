# The cases of bench/study_bench.sh: four Charpy cuts (2 ms each, the blade's approach and
# first contact), the same case four times so that every case costs the same.
scenario: ../scenarios/charpy_cutting.yaml
vary:
  solver.duration: [2 ms, 2 ms, 2 ms, 2 ms]
outputs: [peak_cutting_force_N, steps]
