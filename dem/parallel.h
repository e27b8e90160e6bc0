// The step's parallel loops: work split into chunks whose results do not depend on which
// thread runs them or on how many threads there are, so that a World gives bit-identical
// results for every thread count (docs/dem.md, "Threads"). Each chunk writes only its own
// outputs; sums over chunks are taken afterwards, in chunk order, by the calling thread.
// The chunks run on a persistent team of threads per calling thread (dem/parallel.cpp): its
// workers wait spinning between the step's stages, and take chunks one at a time from a
// shared counter, so that a stage costs a fraction of a microsecond to hand out (a libgomp
// parallel region cost a few) and a worker that the system has not scheduled holds up
// nothing but the chunk it took. Internal to dem/.
#pragma once

#include <algorithm>
#include <memory>
#include <type_traits>

namespace dem {

/// A job's chunk: function(context, chunk).
using ChunkFunction = void (*)(void* context, int chunk);

/// Runs function(context, chunk) for every chunk in [0, chunkCount) on the calling thread and
/// up to threads - 1 workers of its team (started at the first call, kept until the calling
/// thread ends), and returns when every chunk has run. Called from inside a chunk, it runs the
/// chunks on the calling thread alone. dem/parallel.cpp.
void runChunksOnTeam(int chunkCount, int threads, ChunkFunction function, void* context);

/// Jobs that runChunksOnTeam has handed to the calling thread's team so far (the tests count
/// them to see which stages ran on the threads).
long long teamJobCount();

/// Runs body(chunk) for every chunk in [0, chunkCount), on up to `threads` threads (the
/// calling thread alone when threads <= 1 or there is one chunk).
template <class Body>
void forEachChunk(int chunkCount, int threads, Body&& body) {
  if (threads > 1 && chunkCount > 1) {
    using BodyType = std::remove_reference_t<Body>;
    void* context = const_cast<void*>(static_cast<const void*>(std::addressof(body)));
    runChunksOnTeam(chunkCount, threads, [](void* c, int chunk) { (*static_cast<BodyType*>(c))(chunk); }, context);
    return;
  }
  for (int chunk = 0; chunk < chunkCount; ++chunk) body(chunk);
}

/// [begin, end) of part `part` of `parts` equal parts of [0, count), each boundary a multiple
/// of `align` (for work whose result does not depend on the split: the straight loops).
inline void splitRange(int count, int parts, int part, int align, int* begin, int* end) {
  const int units = (count + align - 1) / align;
  *begin = std::min(count, units * part / parts * align);
  *end = std::min(count, units * (part + 1) / parts * align);
}

}  // namespace dem
