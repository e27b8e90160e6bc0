#!/usr/bin/env bash
# Times agridem against a peer DEM code on the same work, interleaved in one run of the
# peers' own run_all.sh (docs/performance.md).
#
#   bench/vs_peers.sh settle|packed|bonded
#
#   settle, packed: agridem_bench_case against LIGGGHTS (STL floor / STL box), one thread
#   bonded:         agridem_bench_bonded against YADE, one thread
#
# What it does:
#   1. installs the peers' Debian packages if a program is missing (liggghts lammps yade time;
#      sudo only when not root);
#   2. builds agridem's bench programs in Release in BUILD_DIR (configured if needed);
#   3. copies the peers' folder (read-only in place) to a scratch folder (mktemp -d);
#   4. runs that copy's run_all.sh with ONLY restricted to the peer and agridem on one thread,
#      REPEATS runs each, interleaved, under a time limit;
#   5. prints the peers' summary, the per-repeat ratios, and as its last line
#        <case> agridem=<particle-steps/s> peer=<code>:<particle-steps/s> ratio=<agridem/peer>
#      from the medians of the REPEATS loop times.
#
# Environment:
#   PEERS_DIR   required: the folder of the peers' benchmark suite (its run_all.sh and inputs/;
#               it is not part of this repository; docs/performance.md)
#   BUILD_DIR   agridem's bench build folder (default: <repo>/build-bench)
#   REPEATS     runs per code (default 3)
#   LIMIT_S     time limit of the whole run_all.sh call in seconds (default 600)
#   JOBS        parallel compile jobs (default 2)
#   SKIP_BUILD=1    time the program already built in BUILD_DIR (e.g. while the tree is mid-edit)
#   KEEP_SCRATCH=1  keep the scratch copy with the peers' logs (its path is printed)
# Exit status: 0 when both codes ran and the line was printed; 1 otherwise.
set -euo pipefail

CASE=${1:-}
case "$CASE" in
  settle) PEER=liggghts; TARGET=agridem_bench_case ;;
  packed) PEER=liggghts; TARGET=agridem_bench_case ;;
  bonded) PEER=yade;     TARGET=agridem_bench_bonded ;;
  *) echo "usage: $0 settle|packed|bonded" >&2; exit 2 ;;
esac

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PEERS_DIR=${PEERS_DIR:-}
BUILD_DIR=${BUILD_DIR:-$REPO/build-bench}
REPEATS=${REPEATS:-3}
LIMIT_S=${LIMIT_S:-600}
JOBS=${JOBS:-2}

say() { echo "vs_peers: $*" >&2; }
fail() { say "$*"; exit 1; }

[ -n "$PEERS_DIR" ] || fail "PEERS_DIR is not set: set it to the folder of the peers' benchmark suite (run_all.sh and inputs/; docs/performance.md), e.g. PEERS_DIR=/path/to/peers"
[ -x "$PEERS_DIR/run_all.sh" ] || [ -f "$PEERS_DIR/run_all.sh" ] ||
  fail "no run_all.sh in PEERS_DIR=$PEERS_DIR (set PEERS_DIR to the peers' folder)"
PEERS_DIR=$(cd "$PEERS_DIR" && pwd)

# ---- 1. the peers' programs ----
missing=()
for b in liggghts lmp yade mpirun /usr/bin/time python3; do
  command -v "$b" >/dev/null 2>&1 || missing+=("$b")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "missing: ${missing[*]}; installing liggghts lammps yade time"
  SUDO=()
  [ "$(id -u)" = 0 ] || SUDO=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get install -y liggghts lammps yade time ||
    { "${SUDO[@]}" apt-get update && "${SUDO[@]}" apt-get install -y liggghts lammps yade time; } ||
    fail "could not install the peers' packages"
fi

# ---- 2. agridem's bench programs, Release ----
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  say "configuring $BUILD_DIR (Release)"
  GEN=()
  command -v ninja >/dev/null 2>&1 && GEN=(-G Ninja)
  cmake -S "$REPO" -B "$BUILD_DIR" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DAGRIDEM_BUILD_BENCH=ON -DAGRIDEM_BUILD_TESTS=OFF >&2 || fail "cmake configure failed"
fi
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD_DIR/CMakeCache.txt")
[ "$build_type" = Release ] || fail "$BUILD_DIR is a '$build_type' build; speed is measured in Release only"
if ! grep -rqsE "add_executable\(\s*$TARGET(\s|\))" "$REPO/bench"; then
  fail "$CASE: agridem has no program $TARGET in this tree yet (no add_executable in bench/), so the $CASE case cannot be timed"
fi
if [ "${SKIP_BUILD:-0}" = 1 ]; then
  say "SKIP_BUILD=1: timing the $TARGET already in $BUILD_DIR, not rebuilt"
else
  cmake --build "$BUILD_DIR" --target "$TARGET" -j "$JOBS" >&2 || fail "building $TARGET failed"
fi
BIN=$(find "$BUILD_DIR" -type f -name "$TARGET" -perm -u+x | head -1)
[ -n "$BIN" ] || fail "built $TARGET but cannot find the executable under $BUILD_DIR"

# ---- 3. a writable copy of the peers' folder ----
SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/agridem_vs_peers.XXXXXX")
cleanup() { if [ "${KEEP_SCRATCH:-0}" = 1 ]; then say "kept $SCRATCH"; else rm -rf "$SCRATCH"; fi; }
trap cleanup EXIT
cp -r "$PEERS_DIR/." "$SCRATCH/peers"
chmod -R u+w "$SCRATCH/peers"
rm -rf "$SCRATCH/peers/logs"

# ---- 4. interleaved runs, one thread ----
# run_all.sh matches ONLY against "code/case/threads" (e.g. liggghts/settle/1); anchored so
# that settle_plane, packed_plane and the 2-thread runs are skipped.
ONLY="^(${PEER}/${CASE}/1|ours/${CASE}/1)\$"
ours_cmd="$(printf '%q' "$BIN")"
[ "$CASE" = bonded ] || ours_cmd="$ours_cmd $CASE"
say "$(date -Is) load: $(cut -d' ' -f1-3 /proc/loadavg); ONLY='$ONLY' REPEATS=$REPEATS; ours: $ours_cmd"
env_args=(ONLY="$ONLY" REPEATS="$REPEATS" OURS_SETTLE= OURS_PACKED= OURS_BONDED=)
case "$CASE" in
  settle) env_args+=(OURS_SETTLE="$ours_cmd") ;;
  packed) env_args+=(OURS_PACKED="$ours_cmd") ;;
  bonded) env_args+=(OURS_BONDED="$ours_cmd") ;;
esac
rc=0
# An interrupt of this script also stops the peer or agridem run in progress (trap below).
(cd "$SCRATCH/peers" && exec env "${env_args[@]}" timeout "$LIMIT_S" bash ./run_all.sh) \
  > "$SCRATCH/run_all.out" 2>&1 &
child=$!
# The inner `timeout` of run_all.sh makes process groups of its own: stop the whole tree by id.
tree() { local c; for c in $(ps -o pid= --ppid "$1" 2>/dev/null); do tree "$c"; done; echo "$1"; }
trap 'kill -TERM $(tree "$child") 2>/dev/null; exit 1' INT TERM
wait "$child" || rc=$?
trap - INT TERM
cat "$SCRATCH/run_all.out" >&2
[ "$rc" = 0 ] || say "run_all.sh exited with $rc (124: past LIMIT_S=$LIMIT_S s)"
RES=$(ls -d "$SCRATCH"/peers/logs/run_*/results.tsv 2>/dev/null | tail -1)
[ -n "$RES" ] || fail "run_all.sh wrote no results.tsv"

# agridem's per-stage profile of each run (World::profile(), the PROFILE line)
for f in "$(dirname "$RES")"/ours_"$CASE"_t1_r*.out; do
  if [ -f "$f" ]; then say "$(basename "$f" .out): $(grep -m1 '^PROFILE' "$f" || echo 'no PROFILE line')"; fi
done

# ---- 5. medians, per-repeat ratios, the last line ----
python3 - "$RES" "$CASE" "$PEER" <<'PY'
import statistics, sys
res, case, peer = sys.argv[1:]
rows = [l.rstrip('\n').split('\t') for l in open(res) if l.strip()]
def runs(code):
    return [r for r in rows if r[0] == code and r[1] == case and r[2] == '1']
ours, theirs = runs('ours'), runs(peer)
for name, rs in (('agridem', ours), (peer, theirs)):
    for r in rs:
        print('run %-8s rep=%s %s loop_s=%s proc_s=%s load=%s foreign_cpu_s=%s calib_s=%s' %
              (name, r[3], r[4], r[7], r[8], r[10], r[13], r[15]), file=sys.stderr)
def rate(rs):
    good = [r for r in rs if r[4] == 'ok']
    if not good:
        return None
    n, steps = int(good[0][5]), int(good[0][6])
    return n * steps / statistics.median(float(r[7]) for r in good)
a, p = rate(ours), rate(theirs)
by_rep = {}
for r in ours + theirs:
    if r[4] == 'ok':
        by_rep.setdefault(r[3], {})[r[0]] = int(r[5]) * int(r[6]) / float(r[7])
pair = [v['ours'] / v[peer] for v in by_rep.values() if 'ours' in v and peer in v]
cpu = {}
for r in ours + theirs:
    if r[4] == 'ok':
        cpu.setdefault(r[0], []).append(float(r[12]))
if 'ours' in cpu and peer in cpu:
    # CPU time (user + sys) of the whole process, start-up included: steadier than the loop's
    # wall time when other work competes for the cores, but not the figure of the last line.
    print('process cpu_s medians: agridem %.2f, %s %.2f; cpu ratio %s/agridem %.3f' %
          (statistics.median(cpu['ours']), peer, statistics.median(cpu[peer]), peer,
           statistics.median(cpu[peer]) / statistics.median(cpu['ours'])), file=sys.stderr)
if pair:
    print('per-repeat ratios (agridem/%s, interleaved): %s; median %.3f' %
          (peer, ' '.join('%.3f' % x for x in pair), statistics.median(pair)), file=sys.stderr)
if a is None or p is None:
    print('%s agridem=%s peer=%s:%s ratio=FAIL' % (case, 'FAIL' if a is None else '%.4g' % a, peer,
                                                   'FAIL' if p is None else '%.4g' % p))
    sys.exit(1)
print('%s agridem=%.4g peer=%s:%.4g ratio=%.3f' % (case, a, peer, p, a / p))
PY
