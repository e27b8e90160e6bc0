#!/usr/bin/env bash
# The two targets of agridem sweep (docs/studies.md §8), on studies/charpy_bench.yaml (four
# identical Charpy cases, 10 ms each: the scenario as it is):
#   1. overhead per case: a sweep with --jobs 1 against the same four case files run one after
#      the other by `agridem run` directly; (sweep - direct) / cases is what the study adds per
#      case (validation, case files, table), beside each run's own start-up;
#   2. cases per hour of --jobs 2 against --jobs 1: the ratio of their wall times;
#   3. the study's own work alone: the finished sweep started again (it runs nothing).
# Each measurement REPEATS times, alternating; the medians are printed, and as the last lines
#   study_bench overhead_per_case_s=<...> direct_case_s=<...> overhead_pct=<of the direct case> overhead_pct_of_10s_case=<...>
#   study_bench outside_loop_per_case_s=<...> outside_loop_pct_of_10s_case=<...>
#   study_bench finished_sweep_again_s=<...> per_case_s=<...> pct_of_10s_case=<...>
#   study_bench jobs2_over_jobs1=<median ratio of cases per hour>
#
#   bench/study_bench.sh            (BUILD_DIR: the build folder, default <repo>/build)
# Environment: BUILD_DIR, REPEATS (default 3), STUDY (default studies/charpy_bench.yaml).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
agridem=${BUILD_DIR:-$repo/build}/apps/agridem
study=${STUDY:-$repo/studies/charpy_bench.yaml}
repeats=${REPEATS:-3}
[ -x "$agridem" ] || { echo "study_bench: $agridem not found: build first (README)"; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

now() { date +%s.%N; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

: > "$scratch/sweep1"; : > "$scratch/sweep2"; : > "$scratch/direct"
for r in $(seq "$repeats"); do
  rm -rf "$scratch/s1" "$scratch/s2" "$scratch/d"
  t0=$(now); "$agridem" sweep "$study" -o "$scratch/s1" --jobs 1 -q > /dev/null 2>&1; t1=$(now)
  echo "$t1 - $t0" | bc -l >> "$scratch/sweep1"
  # The same case files, run directly, one after the other.
  cases=("$scratch"/s1/cases/*)
  t0=$(now)
  for c in "${cases[@]}"; do "$agridem" run "$c/case.yaml" -o "$scratch/d/$(basename "$c")" -q > /dev/null 2>&1; done
  t1=$(now)
  echo "$t1 - $t0" | bc -l >> "$scratch/direct"
  t0=$(now); "$agridem" sweep "$study" -o "$scratch/s2" --jobs 2 -q > /dev/null 2>&1; t1=$(now)
  echo "$t1 - $t0" | bc -l >> "$scratch/sweep2"
  echo "repeat $r: sweep --jobs 1 $(tail -1 "$scratch/sweep1") s, direct $(tail -1 "$scratch/direct") s, sweep --jobs 2 $(tail -1 "$scratch/sweep2") s (${#cases[@]} cases)"
done
n=${#cases[@]}
s1=$(median < "$scratch/sweep1"); s2=$(median < "$scratch/sweep2"); d=$(median < "$scratch/direct")
# The median of the per-repeat differences: each repeat's sweep and direct runs saw about the
# same machine.
per=$(paste "$scratch/sweep1" "$scratch/direct" | awk -v n="$n" '{print ($1 - $2) / n}' | median)
dc=$(echo "$d / $n" | bc -l)
echo "medians: sweep --jobs 1 $s1 s, direct $d s, sweep --jobs 2 $s2 s"
printf 'study_bench overhead_per_case_s=%.3f direct_case_s=%.3f overhead_pct=%.2f overhead_pct_of_10s_case=%.2f\n' \
  "$per" "$dc" "$(echo "100 * $per / $dc" | bc -l)" "$(echo "100 * $per / 10" | bc -l)"
# Everything of a case outside its simulation loop (process start, loading, building the model,
# writing the output, and the study's own share), from the last --jobs 1 sweep: the case's wall
# time in results.csv minus the loop's wall_time_s in its summary.json.
outside=$(for c in "${cases[@]}"; do
  n_=$((10#$(basename "$c")))
  total=$(awk -F, -v n="$n_" 'NR > 1 && $1 == n {print $NF}' "$scratch/s1/results.csv")
  loop=$(sed -n 's/.*"wall_time_s": \([0-9.e+-]*\).*/\1/p' "$c/summary.json")
  echo "$total - $loop" | bc -l
done | median)
printf 'study_bench outside_loop_per_case_s=%.3f outside_loop_pct_of_10s_case=%.2f\n' "$outside" "$(echo "100 * $outside / 10" | bc -l)"
# The study's own work without any run: the finished sweep started again (load and validate the
# study and every case, read every summary, write the table), REPEATS times.
: > "$scratch/again"
for r in $(seq "$repeats"); do
  t0=$(now); "$agridem" sweep "$study" -o "$scratch/s1" --jobs 1 -q > /dev/null 2>&1; t1=$(now)
  echo "$t1 - $t0" | bc -l >> "$scratch/again"
done
again=$(median < "$scratch/again")
printf 'study_bench finished_sweep_again_s=%.3f per_case_s=%.3f pct_of_10s_case=%.2f\n' "$again" \
  "$(echo "$again / $n" | bc -l)" "$(echo "100 * $again / $n / 10" | bc -l)"
# Median of the per-repeat ratios.
paste "$scratch/sweep1" "$scratch/sweep2" | awk '{print $1 / $2}' | median | xargs printf 'study_bench jobs2_over_jobs1=%.3f\n'
