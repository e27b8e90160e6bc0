// The persistent team of dem/parallel.h. One team per thread that asks for more than one
// thread (a World steps on one thread at a time; two Worlds stepping on two threads have a
// team each). The calling thread publishes a job in one atomic word; the workers and the
// calling thread take its chunks one at a time by compare-and-swap on that word, and the
// calling thread returns when the count of chunks done reaches the job's count. The order in
// which chunks run never enters a result (each writes only its own outputs).
#include "dem/parallel.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace dem {

namespace {

void cpuRelax() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}

/// How long an idle worker spins before it sleeps (unit: ns). Longer than the gaps between a
/// step's stages (a few us) and than a small world's step (a Charpy step is some 30-50 us on one
/// thread), so that the workers stay awake through a run; short, because a spinning worker
/// takes a core from the rest of the machine (and, on a busy one, from its own calling thread).
/// A sleeping worker costs a stage nothing but the wake-up call: the calling thread takes the
/// chunks meanwhile.
constexpr int64_t kSpinNanoseconds = 50000;

/// The job word: generation (bits 40-63: tells a new job from the last one), threads that may
/// take part (bits 32-39), next chunk to take (bits 16-31), chunk count (bits 0-15). One word,
/// so that a chunk is taken from the job it was counted in: a worker late to a job can only
/// take chunks of the job that is published.
constexpr int kMaxJobChunks = 0xffff;
constexpr uint64_t kNextOne = uint64_t{1} << 16;
uint64_t packJob(uint64_t generation, int threads, int count) {
  return (generation << 40) | (static_cast<uint64_t>(std::min(threads, 255)) << 32) | static_cast<uint64_t>(count);
}
uint64_t jobGeneration(uint64_t word) { return word >> 40; }
int jobThreads(uint64_t word) { return static_cast<int>((word >> 32) & 0xff); }
int jobNext(uint64_t word) { return static_cast<int>((word >> 16) & 0xffff); }
int jobCount(uint64_t word) { return static_cast<int>(word & 0xffff); }

/// Set while this thread runs a chunk: a forEachChunk inside a chunk runs on it alone.
thread_local bool tInsideChunk = false;

int64_t nowNanoseconds() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class Team {
 public:
  Team() = default;
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_stopping.store(true);
    }
    m_wake.notify_all();
    for (std::thread& t : m_workers) t.join();
  }

  /// At least `workers` workers (numbered 1, 2, ...; the calling thread is 0).
  void ensureWorkers(int workers) {
    while (static_cast<int>(m_workers.size()) < workers) {
      const int self = static_cast<int>(m_workers.size()) + 1;
      m_workers.emplace_back([this, self] { workerLoop(self); });
    }
  }

  void run(int count, int threads, ChunkFunction function, void* context) {
    m_function = function;
    m_context = context;
    m_done.store(0, std::memory_order_relaxed);
    m_generation = (m_generation + 1) & 0xffffff;
    // seq_cst store and load: with the sleeper's increment and re-check (workerLoop), either
    // this thread sees the sleeper or the sleeper sees the job.
    m_word.store(packJob(m_generation, threads, count));
    if (m_sleepers.load() > 0) {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_wake.notify_all();
    }
    while (runOneChunk(0)) {
    }
    // The chunks that workers took: wait for them (yield now and then: on a busy machine the
    // worker may be waiting for this core).
    for (int spins = 1; m_done.load(std::memory_order_acquire) < count; ++spins) {
      cpuRelax();
      if ((spins & 255) == 0) std::this_thread::yield();
    }
  }

 private:
  /// Takes the next chunk of the published job and runs it; false when none is left (or the
  /// job is not for thread `self`).
  bool runOneChunk(int self) {
    uint64_t word = m_word.load(std::memory_order_acquire);
    for (;;) {
      if (jobNext(word) >= jobCount(word) || self >= jobThreads(word)) return false;
      if (m_word.compare_exchange_weak(word, word + kNextOne, std::memory_order_acq_rel, std::memory_order_acquire))
        break;
    }
    // The job cannot change under a chunk taken and not done: the caller waits for it.
    tInsideChunk = true;
    m_function(m_context, jobNext(word));
    tInsideChunk = false;
    m_done.fetch_add(1, std::memory_order_release);
    return true;
  }

  void workerLoop(int self) {
    uint64_t seen = jobGeneration(m_word.load());
    int64_t idleSince = nowNanoseconds();
    for (int spins = 0; !m_stopping.load(std::memory_order_relaxed);) {
      const uint64_t generation = jobGeneration(m_word.load(std::memory_order_acquire));
      if (generation != seen) {
        while (runOneChunk(self)) {
        }
        seen = generation;
        spins = 0;
        idleSince = nowNanoseconds();
        continue;
      }
      cpuRelax();
      if ((++spins & 255) != 0 || nowNanoseconds() - idleSince < kSpinNanoseconds) continue;
      std::unique_lock<std::mutex> lock(m_mutex);
      m_sleepers.fetch_add(1);
      m_wake.wait(lock, [&] { return m_stopping.load() || jobGeneration(m_word.load()) != seen; });
      m_sleepers.fetch_sub(1);
      spins = 0;
      idleSince = nowNanoseconds();
    }
  }

  // The word that workers spin on and the done count on lines of their own, away from the
  // fields that only the calling thread writes.
  alignas(64) std::atomic<uint64_t> m_word{0};
  alignas(64) std::atomic<int> m_done{0};
  alignas(64) ChunkFunction m_function = nullptr;  // written before the job word, read after a take
  void* m_context = nullptr;
  uint64_t m_generation = 0;
  std::atomic<int> m_sleepers{0};
  std::atomic<bool> m_stopping{false};
  std::mutex m_mutex;
  std::condition_variable m_wake;
  std::vector<std::thread> m_workers;
};

thread_local std::unique_ptr<Team> tTeam;
thread_local long long tTeamJobs = 0;

/// A job of more than kMaxJobChunks chunks, run as groups of consecutive chunks.
struct GroupedJob {
  ChunkFunction function;
  void* context;
  int chunkCount, groupSize;
};

}  // namespace

void runChunksOnTeam(int chunkCount, int threads, ChunkFunction function, void* context) {
  if (tInsideChunk || threads <= 1 || chunkCount <= 1) {
    for (int chunk = 0; chunk < chunkCount; ++chunk) function(context, chunk);
    return;
  }
  if (chunkCount > kMaxJobChunks) {
    GroupedJob job{function, context, chunkCount, (chunkCount + kMaxJobChunks - 1) / kMaxJobChunks};
    const int groups = (chunkCount + job.groupSize - 1) / job.groupSize;
    runChunksOnTeam(
        groups, threads,
        [](void* c, int group) {
          const GroupedJob& g = *static_cast<const GroupedJob*>(c);
          const int end = std::min(g.chunkCount, (group + 1) * g.groupSize);
          for (int chunk = group * g.groupSize; chunk < end; ++chunk) g.function(g.context, chunk);
        },
        &job);
    return;
  }
  if (!tTeam) tTeam = std::make_unique<Team>();
  tTeam->ensureWorkers(std::min(threads, 255) - 1);
  ++tTeamJobs;
  tTeam->run(chunkCount, threads, function, context);
}

long long teamJobCount() { return tTeamJobs; }

}  // namespace dem
