#!/usr/bin/env bash
# The study's scenarios at the program's speed: `agridem run` as a user runs it, output
# included (docs/performance.md, "Output and profile").
#
#   bench/scenarios.sh [--against <commit>] [VARIANT ...]
#
# Variants (default: all five):
#   charpy_cutting, three_point_bending, side_compression   the scenario files as they are
#   three_point_bending_real_rate, side_compression_real_rate
#                                                           --real-rate, stopped after STEPS steps
#
# What it does:
#   1. builds `agridem` in Release in BUILD_DIR (and with --against, <commit> in a git worktree
#      in a scratch folder, built in its build-bench folder, as bench/ab.sh does);
#   2. runs each variant REPEATS times (with --against: old and new alternating, so that both
#      see the same machine state), output into the scratch folder;
#   3. prints per variant, from the medians over the repeats of the step loop's wall time per
#      DEM step (summary.json: wall_time_s / steps, set-up excluded),
#        <variant> us_per_step=<x> particle_steps_per_s=<y> threads=<n>
#      (`threads` as the summary reports it); with --against the old and the new line, each
#      prefixed by `old ` / `new `, and `<variant> ratio=<old us_per_step / new us_per_step>`.
#
# Environment:
#   BUILD_DIR   the current tree's bench build folder (default: <repo>/build-bench)
#   REPEATS     runs per build and variant (default 3)
#   STEPS       steps of the real-rate variants (default 20000)
#   MAX_STEPS   if set, every variant stops after this many steps (a quick check of the script)
#   THREADS     if set, `--threads THREADS` for every run (default: the program's, every core;
#               a commit before the threads accepts the option and runs on one)
#   JOBS        parallel compile jobs (default 2)
#   CMAKE_ARGS  more arguments for configuring a build folder the script creates (e.g.
#               -DCMAKE_CXX_COMPILER_LAUNCHER=ccache; an existing BUILD_DIR keeps its own)
#   SCRATCH_DIR where the scratch folder is made (default: the system's temporary folder; under
#               ccache's base folder the old build reuses the current tree's objects)
#   KEEP_SCRATCH=1  keep the scratch folder (its path is printed)
# Exit status: 0 when every run finished; 1 otherwise; 2 on bad usage.
set -euo pipefail

usage() { echo "usage: $0 [--against <commit>] [VARIANT ...]" >&2; exit 2; }
OLD=
VARIANTS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --against) [ $# -ge 2 ] || usage; OLD=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    -*) usage ;;
    *) VARIANTS+=("$1"); shift ;;
  esac
done
ALL=(charpy_cutting three_point_bending side_compression three_point_bending_real_rate side_compression_real_rate)
[ ${#VARIANTS[@]} -gt 0 ] || VARIANTS=("${ALL[@]}")
for v in "${VARIANTS[@]}"; do
  case " ${ALL[*]} " in *" $v "*) ;; *) echo "$v: not a variant (${ALL[*]})" >&2; exit 2 ;; esac
done

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$REPO/build-bench}
REPEATS=${REPEATS:-3}
STEPS=${STEPS:-20000}
MAX_STEPS=${MAX_STEPS:-}
JOBS=${JOBS:-2}

say() { echo "scenarios: $*" >&2; }
fail() { say "$*"; exit 1; }

if [ -n "$OLD" ]; then
  git -C "$REPO" rev-parse --verify --quiet "$OLD^{commit}" >/dev/null || fail "$OLD: not a commit of $REPO"
fi

SCRATCH=$(mktemp -d ${SCRATCH_DIR:+-p "$SCRATCH_DIR"})
cleanup() {
  [ -z "$OLD" ] || git -C "$REPO" worktree remove --force "$SCRATCH/old-tree" >/dev/null 2>&1 || true
  if [ "${KEEP_SCRATCH:-0}" = 1 ]; then say "scratch kept: $SCRATCH"; else rm -rf "$SCRATCH"; fi
}
trap cleanup EXIT

GEN=()
command -v ninja >/dev/null 2>&1 && GEN=(-G Ninja)
build() {  # build <source> <build folder>
  if [ ! -f "$2/CMakeCache.txt" ]; then
    # shellcheck disable=SC2086  # CMAKE_ARGS: words on purpose
    cmake -S "$1" -B "$2" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DAGRIDEM_BUILD_TESTS=OFF \
      -DAGRIDEM_BUILD_BENCH=OFF ${CMAKE_ARGS:-} >&2 || fail "cmake configure of $1 failed"
  fi
  local type
  type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$2/CMakeCache.txt")
  [ "$type" = Release ] || fail "$2 is a '$type' build; speed is measured in Release only"
  cmake --build "$2" --target agridem -j "$JOBS" >&2 || fail "build of agridem in $2 failed"
}

say "building agridem of the current tree in $BUILD_DIR"
build "$REPO" "$BUILD_DIR"
SIDES=(new)
if [ -n "$OLD" ]; then
  say "building agridem of $OLD in $SCRATCH/old-tree/build-bench"
  git -C "$REPO" worktree add --detach "$SCRATCH/old-tree" "$OLD" >&2 || fail "git worktree add $OLD failed"
  build "$SCRATCH/old-tree" "$SCRATCH/old-tree/build-bench"
  SIDES=(old new)
fi

# A top-level number of summary.json (its keys are indented by two spaces; deeper ones more).
summary_number() {  # summary_number <file> <key>
  sed -n "s/^  \"$2\": \([-0-9.eE+]*\),\{0,1\}\$/\1/p" "$1" | head -1
}
median() {
  sort -g | awk '{v[NR] = $1} END {if (NR == 0) exit 1; print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}

run_variant() {  # run_variant <old|new> <variant>: appends "us_per_step particles threads" to a file
  local side=$1 variant=$2 scenario=$2 bin tree out
  local args=()
  bin=$BUILD_DIR/apps/agridem
  tree=$REPO
  if [ "$side" = old ]; then bin=$SCRATCH/old-tree/build-bench/apps/agridem; tree=$SCRATCH/old-tree; fi
  case "$variant" in
    *_real_rate) scenario=${variant%_real_rate}; args+=(--real-rate --steps "${MAX_STEPS:-$STEPS}") ;;
    *) [ -z "$MAX_STEPS" ] || args+=(--steps "$MAX_STEPS") ;;
  esac
  [ -z "${THREADS:-}" ] || args+=(--threads "$THREADS")
  out=$SCRATCH/out-$side
  rm -rf "$out"
  if ! "$bin" run "$tree/scenarios/$scenario.yaml" -o "$out" -q "${args[@]}" >"$SCRATCH/run.txt" 2>&1; then
    say "$side $variant failed:"; cat "$SCRATCH/run.txt" >&2; return 1
  fi
  local wall steps particles threads
  wall=$(summary_number "$out/summary.json" wall_time_s)
  steps=$(summary_number "$out/summary.json" steps)
  particles=$(summary_number "$out/summary.json" particle_count)
  threads=$(summary_number "$out/summary.json" threads)
  [ -n "$wall" ] && [ -n "$steps" ] && [ "$steps" != 0 ] || { say "$side $variant: no steps in summary.json"; return 1; }
  awk -v w="$wall" -v s="$steps" -v p="$particles" -v t="$threads" \
    'BEGIN { printf "%.6g %s %s\n", 1e6 * w / s, p, t }' >>"$SCRATCH/$side-$variant.runs"
}

say "$(date -Is) load: $(cut -d' ' -f1-3 /proc/loadavg); REPEATS=$REPEATS, STEPS=$STEPS${MAX_STEPS:+, MAX_STEPS=$MAX_STEPS}"
status=0
for variant in "${VARIANTS[@]}"; do
  for ((r = 1; r <= REPEATS; r++)); do
    for side in "${SIDES[@]}"; do
      run_variant "$side" "$variant" || status=1
    done
  done
  for side in "${SIDES[@]}"; do
    f=$SCRATCH/$side-$variant.runs
    [ -s "$f" ] || continue
    us=$(cut -d' ' -f1 "$f" | median)
    read -r _ particles threads < <(tail -1 "$f")
    prefix=
    [ -z "$OLD" ] || prefix="$side "
    awk -v pre="$prefix" -v v="$variant" -v us="$us" -v p="$particles" -v t="$threads" \
      'BEGIN { printf "%s%s us_per_step=%.2f particle_steps_per_s=%.4g threads=%d\n", pre, v, us, p * 1e6 / us, t }'
    echo "$us" >"$SCRATCH/$side-$variant.median"
  done
  if [ -n "$OLD" ] && [ -s "$SCRATCH/old-$variant.median" ] && [ -s "$SCRATCH/new-$variant.median" ]; then
    awk -v v="$variant" -v o="$(cat "$SCRATCH/old-$variant.median")" -v n="$(cat "$SCRATCH/new-$variant.median")" \
      'BEGIN { printf "%s ratio=%.3f\n", v, o / n }'
  fi
done
exit $status
