#!/usr/bin/env bash
# The cost of one stray: `agridem_bench_case packed` against `agridem_bench_case packed --stray`
# (the same 4000 spheres and one more falling at 50 m/s, STRAY_DEPTH below them), run
# alternately in one go so that both see the same machine state (docs/performance.md,
# "Neighbour search").
#
#   bench/stray_ratio.sh [program]     (default: build/bench/agridem_bench_case)
#
# Environment:
#   PEERS_DIR   required: the folder of the peers' benchmark suite (its run_all.sh and inputs/;
#               it is not part of this repository; docs/performance.md)
#   STEPS       steps per run (default 3000)
#   REPEATS     runs per variant (default 5)
#   STRAY_DEPTH where the stray starts, below the lowest sphere (unit: m; default 10)
# Prints per run the loop time and the PROFILE's rebuilds and broadphase seconds, then
#   stray plain_loop_s=<median> stray_loop_s=<median> ratio=<stray/plain> min_ratio=<of the minima>
#         plain_rebuilds=<n> stray_rebuilds=<n>
# (one line). The minima are the steadier figure on a machine shared with other work.
# Exit status: 0 when every run finished; 1 otherwise.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PROGRAM=${1:-$REPO/build/bench/agridem_bench_case}
PEERS_DIR=${PEERS_DIR:-}
STEPS=${STEPS:-3000}
REPEATS=${REPEATS:-5}
STRAY_DEPTH=${STRAY_DEPTH:-10}

[ -x "$PROGRAM" ] || { echo "stray_ratio: $PROGRAM: not an executable (build the agridem_bench_case target)" >&2; exit 1; }
[ -n "$PEERS_DIR" ] || { echo "stray_ratio: PEERS_DIR is not set: set it to the folder of the peers' benchmark suite (run_all.sh and inputs/; docs/performance.md), e.g. PEERS_DIR=/path/to/peers" >&2; exit 1; }
[ -f "$PEERS_DIR/inputs/packed_atoms.txt" ] || { echo "stray_ratio: no inputs/packed_atoms.txt in PEERS_DIR=$PEERS_DIR" >&2; exit 1; }

field() {  # field NAME LINE: the value of NAME=... in LINE
  sed -n "s/.*[ ]$1=\([^ ]*\).*/\1/p" <<<" $2"
}
minimum() {  # smallest of the arguments
  printf '%s\n' "$@" | sort -g | head -n 1
}
median() {  # median of the arguments
  printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}

plain=() stray=() plainRebuilds=0 strayRebuilds=0
for ((r = 1; r <= REPEATS; ++r)); do
  for variant in plain stray; do
    args=(packed --steps "$STEPS" --inputs "$PEERS_DIR/inputs")
    [ "$variant" = stray ] && args+=(--stray-depth "$STRAY_DEPTH")
    out=$("$PROGRAM" "${args[@]}") || { echo "stray_ratio: $variant run $r failed" >&2; exit 1; }
    result=$(grep '^RESULT' <<<"$out")
    profile=$(grep '^PROFILE' <<<"$out")
    loop=$(field loop_s "$result")
    rebuilds=$(field rebuilds "$profile")
    echo "run $r $variant loop_s=$loop rebuilds=$rebuilds broadphase_s=$(field broadphase_s "$profile") pair_forces_s=$(field pair_forces_s "$profile")"
    if [ "$variant" = plain ]; then plain+=("$loop"); plainRebuilds=$rebuilds; else stray+=("$loop"); strayRebuilds=$rebuilds; fi
  done
done
p=$(median "${plain[@]}")
s=$(median "${stray[@]}")
pm=$(minimum "${plain[@]}")
sm=$(minimum "${stray[@]}")
echo "stray plain_loop_s=$p stray_loop_s=$s ratio=$(awk -v a="$s" -v b="$p" 'BEGIN {printf "%.3f", a / b}')" \
  "min_ratio=$(awk -v a="$sm" -v b="$pm" 'BEGIN {printf "%.3f", a / b}') plain_rebuilds=$plainRebuilds stray_rebuilds=$strayRebuilds"
