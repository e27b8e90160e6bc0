#!/usr/bin/env bash
# Runs every agridem result that docs/validation.md and docs/new-cutter.md quote, into results/.
#
#   bash tools/run_validation.sh [--real-rate] [AGRIDEM]
#
# AGRIDEM: the agridem program (default build/apps/agridem). Run from the repository root.
# Without --real-rate (about 10 minutes on one core): the Charpy cuts (the two scenarios and the
# full pass at three gaps of the fixing unit), the cut variants of
# docs/validation.md §1, bending and compression at the scenarios' speed-up (x100) and at x10.
# With --real-rate, also bending and compression at the study's rates (bending to 9.56 s of its
# 15 s, compression 11.5 s of simulated time: about 3.8 and 4.6 million steps, 40-75 minutes each).
# The figures are then read with tools/validation_stats.py (commands in docs/validation.md).
set -euo pipefail

REAL_RATE=0
if [ "${1:-}" = "--real-rate" ]; then REAL_RATE=1; shift; fi
AGRIDEM=${1:-build/apps/agridem}
[ -x "$AGRIDEM" ] || { echo "run_validation: $AGRIDEM is not an executable program (build first)" >&2; exit 1; }
[ -f scenarios/charpy_cutting.yaml ] || { echo "run_validation: run from the repository root" >&2; exit 1; }

run() {  # run NAME FILE [options...]: one result folder results/NAME
  local name=$1 file=$2
  shift 2
  echo "run_validation: $name" >&2
  "$AGRIDEM" run "$file" -o "results/$name" --overwrite -q "$@"
}

# Cut variants: each changes one thing of charpy_cutting.yaml (relative includes are relative
# to the including file).
mkdir -p results/variants
S=../../scenarios/charpy_cutting.yaml
printf 'name: cut_long\ninclude: %s\nsolver:\n  duration: 20 ms\n' "$S" > results/variants/cut_long.yaml
printf 'name: cut_long_fix3\ninclude: %s\nparts:\n  fixing_unit:\n    position: [0, 0, 2 mm]\nsolver:\n  duration: 20 ms\n' "$S" > results/variants/cut_long_fix3.yaml
printf 'name: cut_mass\ninclude: %s\nspecimen:\n  target_mass: 42.52 g\n' "$S" > results/variants/cut_mass.yaml
printf 'name: cut_gap01\ninclude: %s\nspecimen:\n  gap_tolerance: 0.1\n' "$S" > results/variants/cut_gap01.yaml
printf 'name: cut_gap03\ninclude: %s\nspecimen:\n  gap_tolerance: 0.3\n' "$S" > results/variants/cut_gap03.yaml
printf 'name: cut_fix3\ninclude: %s\nparts:\n  fixing_unit:\n    position: [0, 0, 2 mm]\n' "$S" > results/variants/cut_fix3.yaml
printf 'name: cut_pithc\ninclude: %s\nbond_types:\n  pith_tangential:\n    compression_strength: 0.75 MPa\n' "$S" > results/variants/cut_pithc.yaml

run charpy_cutting scenarios/charpy_cutting.yaml
run charpy_cutting_serrated scenarios/charpy_cutting_serrated.yaml
# The study's test as a full pass, at the fixing unit's gap of 1, 0.5 and 3 mm (§1, "Work by phase").
run charpy_cutting_full_pass scenarios/charpy_cutting_full_pass.yaml
run full_pass_gap05 scenarios/charpy_cutting_full_pass.yaml --set "parts.fixing_unit.position[2]=-0.5 mm"
run full_pass_gap3 scenarios/charpy_cutting_full_pass.yaml --set "parts.fixing_unit.position[2]=2 mm"
for v in cut_long cut_long_fix3 cut_mass cut_gap01 cut_gap03 cut_fix3 cut_pithc; do
  run "$v" "results/variants/$v.yaml"
done
run three_point_bending scenarios/three_point_bending.yaml
run bending_x10 scenarios/three_point_bending.yaml --speedup 10
run side_compression scenarios/side_compression.yaml
run compression_x10 scenarios/side_compression.yaml --speedup 10
if [ "$REAL_RATE" = 1 ]; then
  # Stopped at 9.5563 s (31.9 mm of tool travel): particles that fall off the supports fall
  # freely (no floor) and slow the rest of the run tenfold (docs/validation.md §2).
  run bending_real_rate scenarios/three_point_bending.yaml --real-rate --duration 9.5563
  run compression_real_rate scenarios/side_compression.yaml --real-rate
fi
echo "run_validation: done; results in results/" >&2
