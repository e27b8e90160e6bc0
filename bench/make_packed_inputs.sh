#!/usr/bin/env bash
# Writes a larger copy of the peers' "packed" case for agridem_bench_case: the same spheres,
# FCC lattice and contact overlap (the peers' geometry: radius 2.57623 mm, nearest neighbours
# at 2 R (1 - 2e-4), lattice step 3.64261074 mm, {100} faces on all sides, at rest), on N x N x N
# sites with i + j + k even, in an open box whose floor and side walls touch the outer spheres.
# N = 59 (the default) gives 102 690 spheres, the "1e5-sphere packed case"; N = 20 gives the
# peers' 4000.
#
#   bash bench/make_packed_inputs.sh [N] [DIR]       # default 59 and bench_inputs_packed
#   THREADS=2 build/bench/agridem_bench_case packed --inputs DIR --steps 200
#
# DIR gets packed_atoms.txt (x y z r vx vy vz, SI) and box.stl (metres: the floor and four side
# walls, two triangles each, normals inward, the walls 10 mm above the packing's top).
set -euo pipefail
n=${1:-59}
dir=${2:-bench_inputs_packed}
if ! [[ "$n" =~ ^[0-9]+$ ]] || (( n < 2 || n > 200 )); then
  echo "make_packed_inputs.sh: N must be an integer from 2 to 200 (sites per axis), got '$n'" >&2
  exit 2
fi
mkdir -p "$dir"
awk -v n="$n" 'BEGIN {
  r = 0.00257623; a = 0.00364261074; c = (n - 1) / 2.0
  for (k = 0; k < n; ++k) for (j = 0; j < n; ++j) for (i = 0; i < n; ++i)
    if ((i + j + k) % 2 == 0)
      printf "%.10g %.10g %.10g %.10g 0 0 0\n", (i - c) * a, (j - c) * a, r + k * a, r
}' > "$dir/packed_atoms.txt.tmp"
awk -v n="$n" 'function facet(nx, ny, nz, x1, y1, z1, x2, y2, z2, x3, y3, z3) {
    printf " facet normal %g %g %g\n  outer loop\n", nx, ny, nz
    printf "   vertex %.10g %.10g %.10g\n   vertex %.10g %.10g %.10g\n   vertex %.10g %.10g %.10g\n", x1, y1, z1, x2, y2, z2, x3, y3, z3
    printf "  endloop\n endfacet\n"
  }
  BEGIN {
    r = 0.00257623; a = 0.00364261074
    w = (n - 1) / 2.0 * a + r              # the side walls touch the outer spheres
    top = 2 * r + (n - 1) * a + 0.01       # 10 mm above the packing
    print "solid box"
    facet(0, 0, 1, -w, -w, 0, w, -w, 0, -w, w, 0); facet(0, 0, 1, w, -w, 0, w, w, 0, -w, w, 0)
    facet(1, 0, 0, -w, -w, 0, -w, w, 0, -w, -w, top); facet(1, 0, 0, -w, w, 0, -w, w, top, -w, -w, top)
    facet(-1, 0, 0, w, -w, 0, w, -w, top, w, w, 0); facet(-1, 0, 0, w, w, 0, w, -w, top, w, w, top)
    facet(0, 1, 0, -w, -w, 0, -w, -w, top, w, -w, 0); facet(0, 1, 0, w, -w, 0, -w, -w, top, w, -w, top)
    facet(0, -1, 0, -w, w, 0, w, w, 0, -w, w, top); facet(0, -1, 0, w, w, 0, w, w, top, -w, w, top)
    print "endsolid box"
  }' > "$dir/box.stl.tmp"
mv "$dir/packed_atoms.txt.tmp" "$dir/packed_atoms.txt"
mv "$dir/box.stl.tmp" "$dir/box.stl"
echo "$dir: $(wc -l < "$dir/packed_atoms.txt") spheres on $n^3 FCC sites, box.stl (10 triangles)"
