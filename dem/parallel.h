// The step's parallel loops (OpenMP, GCC's libgomp): work split into chunks whose results do
// not depend on which thread runs them or on how many threads there are, so that a World
// gives bit-identical results for every thread count (docs/dem.md, "Threads"). Each chunk
// writes only its own outputs; sums over chunks are taken afterwards, in chunk order, by the
// calling thread. Internal to dem/.
#pragma once

#include <algorithm>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace dem {

/// Runs body(chunk) for every chunk in [0, chunkCount), on up to `threads` threads (one when
/// threads <= 1, or without OpenMP).
template <class Body>
void forEachChunk(int chunkCount, int threads, Body&& body) {
#if defined(_OPENMP)
  if (threads > 1 && chunkCount > 1) {
#pragma omp parallel for num_threads(std::min(threads, chunkCount)) schedule(static)
    for (int chunk = 0; chunk < chunkCount; ++chunk) body(chunk);
    return;
  }
#endif
  for (int chunk = 0; chunk < chunkCount; ++chunk) body(chunk);
}

/// The number of the thread running the current chunk of forEachChunk, from 0 to its
/// `threads` - 1 (0 outside it): for per-thread scratch whose use does not depend on which
/// chunks a thread gets.
inline int chunkThread() {
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// [begin, end) of part `part` of `parts` equal parts of [0, count), each boundary a multiple
/// of `align` (for work whose result does not depend on the split: the straight loops).
inline void splitRange(int count, int parts, int part, int align, int* begin, int* end) {
  const int units = (count + align - 1) / align;
  *begin = std::min(count, units * part / parts * align);
  *end = std::min(count, units * (part + 1) / parts * align);
}

}  // namespace dem
