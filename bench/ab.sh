#!/usr/bin/env bash
# A/B of a benchmark program: an older commit against the current tree, alternating runs in
# one go so that both see the same machine state (docs/performance.md §6).
#
#   bench/ab.sh <old-commit> [bonded|settle|packed]      (default: bonded)
#
#   bonded:         agridem_bench_bonded, once per bond law in LAWS
#   settle, packed: agridem_bench_case <case>
#
# What it does:
#   1. builds the program in Release for the current tree (BUILD_DIR) and for <old-commit>
#      (checked out with `git worktree` in a scratch folder and built there);
#   2. copies the peers' inputs to the scratch folder;
#   3. runs old and new REPEATS times each, alternating, STEPS steps;
#   4. prints the medians and minima of the loop time and of each stage of the PROFILE line,
#      the physics of the last run of each (the RESULT line without its timings, the STATE
#      line), and as the last line per variant
#        ab <case> <variant> old=<particle-steps/s> new=<particle-steps/s> ratio=<new/old>
#      from the medians of the loop times.
#
# Environment:
#   PEERS_DIR   required: the folder of the peers' benchmark suite (its run_all.sh and inputs/;
#               it is not part of this repository; docs/performance.md)
#   BUILD_DIR   the current tree's bench build folder (default: <repo>/build-bench)
#   STEPS       steps per run (default: 20000 for bonded and settle, 3000 for packed)
#   REPEATS     runs per build and variant (default 7)
#   LAWS        bond laws for bonded (default "parallel timoshenko")
#   JOBS        parallel compile jobs (default 2)
#   KEEP_SCRATCH=1  keep the scratch folder (old build and inputs; its path is printed)
# Exit status: 0 when every run finished; 1 otherwise.
set -euo pipefail

OLD=${1:-}
CASE=${2:-bonded}
[ -n "$OLD" ] || { echo "usage: $0 <old-commit> [bonded|settle|packed]" >&2; exit 2; }
case "$CASE" in
  bonded) TARGET=agridem_bench_bonded; DEFAULT_STEPS=20000; VARIANTS=${LAWS:-parallel timoshenko} ;;
  settle) TARGET=agridem_bench_case; DEFAULT_STEPS=20000; VARIANTS=settle ;;
  packed) TARGET=agridem_bench_case; DEFAULT_STEPS=3000; VARIANTS=packed ;;
  *) echo "usage: $0 <old-commit> [bonded|settle|packed]" >&2; exit 2 ;;
esac
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PEERS_DIR=${PEERS_DIR:-}
BUILD_DIR=${BUILD_DIR:-$REPO/build-bench}
# The runs start in the scratch folder: a relative BUILD_DIR is taken from where the script was called.
BUILD_DIR=$(realpath -m "$BUILD_DIR")
STEPS=${STEPS:-$DEFAULT_STEPS}
REPEATS=${REPEATS:-7}
JOBS=${JOBS:-2}

say() { echo "ab: $*" >&2; }
fail() { say "$*"; exit 1; }

[ -n "$PEERS_DIR" ] || fail "PEERS_DIR is not set: set it to the folder of the peers' benchmark suite (run_all.sh and inputs/; docs/performance.md), e.g. PEERS_DIR=/path/to/peers"
git -C "$REPO" rev-parse --verify --quiet "$OLD^{commit}" >/dev/null || fail "$OLD: not a commit of $REPO"
[ -d "$PEERS_DIR/inputs" ] || fail "no inputs/ in PEERS_DIR=$PEERS_DIR (set PEERS_DIR to the peers' folder)"

SCRATCH=$(mktemp -d)
cleanup() {
  git -C "$REPO" worktree remove --force "$SCRATCH/old-tree" >/dev/null 2>&1 || true
  if [ "${KEEP_SCRATCH:-0}" = 1 ]; then say "scratch kept: $SCRATCH"; else rm -rf "$SCRATCH"; fi
}
trap cleanup EXIT

GEN=()
command -v ninja >/dev/null 2>&1 && GEN=(-G Ninja)
build() {  # build <source> <build folder>
  if [ ! -f "$2/CMakeCache.txt" ]; then
    cmake -S "$1" -B "$2" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DAGRIDEM_BUILD_BENCH=ON \
      -DAGRIDEM_BUILD_TESTS=OFF >&2 || fail "cmake configure of $1 failed"
  fi
  local type
  type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$2/CMakeCache.txt")
  [ "$type" = Release ] || fail "$2 is a '$type' build; speed is measured in Release only"
  cmake --build "$2" --target "$TARGET" -j "$JOBS" >&2 || fail "build of $TARGET in $2 failed"
}

say "building $TARGET of the current tree in $BUILD_DIR"
build "$REPO" "$BUILD_DIR"
say "building $TARGET of $OLD in $SCRATCH/old-build"
git -C "$REPO" worktree add --detach "$SCRATCH/old-tree" "$OLD" >&2 || fail "git worktree add $OLD failed"
build "$SCRATCH/old-tree" "$SCRATCH/old-build"
mkdir -p "$SCRATCH/inputs"
cp "$PEERS_DIR"/inputs/* "$SCRATCH/inputs/"

# "median/minimum" of the numbers on stdin
stats() {
  sort -g | awk '{v[NR] = $1} END {m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.4f/%.4f", m, v[1]}'
}
run() {  # run <old|new> <variant>: the program's output on stdout
  local bin=$SCRATCH/old-build/bench/$TARGET
  [ "$1" = new ] && bin=$BUILD_DIR/bench/$TARGET
  if [ "$CASE" = bonded ]; then
    (cd "$SCRATCH/inputs" && STEPS=$STEPS "$bin" --law "$2")
  else
    (cd "$SCRATCH/inputs" && "$bin" "$2" --steps "$STEPS")
  fi
}

say "$(date -Is) load: $(cut -d' ' -f1-3 /proc/loadavg); case $CASE, STEPS=$STEPS, REPEATS=$REPEATS"
status=0
for variant in $VARIANTS; do
  for side in old new; do : >"$SCRATCH/$side.times"; done
  for ((r = 1; r <= REPEATS; r++)); do
    for side in old new; do
      if ! run "$side" "$variant" >"$SCRATCH/run.txt" 2>&1; then
        say "$side $variant run $r failed:"; cat "$SCRATCH/run.txt" >&2; status=1; continue
      fi
      # loop_s and the PROFILE stages in seconds (keys ending in _s)
      { grep -o 'loop_s=[0-9.]*' "$SCRATCH/run.txt" | head -1
        sed -n 's/^PROFILE //p' "$SCRATCH/run.txt" | tr ' ' '\n' | grep -E '^[a-z_]+_s=' || true
      } | tr '\n' ' ' >>"$SCRATCH/$side.times"
      echo >>"$SCRATCH/$side.times"
      grep -E '^(RESULT|STATE)' "$SCRATCH/run.txt" | tr ' ' '\n' |
        grep -vE '^(RESULT|STATE|loop_s=.*|.*_per_s=.*)$' | tr '\n' ' ' >"$SCRATCH/$side.physics"
      grep -o 'RESULT N=[0-9]*' "$SCRATCH/run.txt" | cut -d= -f2 >"$SCRATCH/n"
    done
  done
  echo "$CASE $variant (median/minimum in s over $REPEATS runs of $STEPS steps):"
  for side in old new; do
    line="  $side:"
    for key in $(tr ' ' '\n' <"$SCRATCH/$side.times" | sed -n 's/=.*//p' | awk '!seen[$0]++'); do
      line+=" $key=$(grep -o "\b$key=[0-9.]*" "$SCRATCH/$side.times" | cut -d= -f2 | stats)"
    done
    echo "$line"
    echo "    physics: $(cat "$SCRATCH/$side.physics" 2>/dev/null)"
  done
  old_s=$(grep -o 'loop_s=[0-9.]*' "$SCRATCH/old.times" | cut -d= -f2 | stats | cut -d/ -f1)
  new_s=$(grep -o 'loop_s=[0-9.]*' "$SCRATCH/new.times" | cut -d= -f2 | stats | cut -d/ -f1)
  awk -v c="$CASE" -v v="$variant" -v o="$old_s" -v nw="$new_s" -v n="$(cat "$SCRATCH/n")" -v steps="$STEPS" 'BEGIN {
    printf "ab %s %s old=%.4g new=%.4g ratio=%.3f\n", c, v, n * steps / o, n * steps / nw, o / nw }'
done
exit $status
