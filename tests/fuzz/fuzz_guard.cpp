// Crash report and watchdog of the fuzz test.
#include "tests/fuzz/fuzz_guard.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

namespace agridem_fuzz {
namespace {

// The current mutant's text, for a signal handler: a plain buffer, no allocation.
std::array<char, 8192> g_text{};
volatile std::sig_atomic_t g_length = 0;

constexpr std::array<int, 5> kSignals = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
std::array<struct sigaction, kSignals.size()> g_previous{};

void writeCurrent() {
  const auto n = static_cast<std::size_t>(g_length);
  if (n == 0) return;
  const char head[] = "\nfuzz: the process died in this mutant:\n";
  [[maybe_unused]] const ssize_t a = ::write(STDERR_FILENO, head, sizeof head - 1);
  [[maybe_unused]] const ssize_t b = ::write(STDERR_FILENO, g_text.data(), n);
}

void onCrash(int signal) {
  writeCurrent();
  g_length = 0;  // said once
  for (std::size_t k = 0; k < kSignals.size(); ++k)
    if (kSignals[k] == signal) sigaction(signal, &g_previous[k], nullptr);
  // A fault runs again on return, into the handler before ours (a sanitizer's report, or the
  // default: the end of the process); an abort is raised again.
  if (signal == SIGABRT) std::raise(signal);
}

}  // namespace

void installCrashReport() {
  for (std::size_t k = 0; k < kSignals.size(); ++k) {
    struct sigaction action {};
    action.sa_handler = onCrash;
    sigemptyset(&action.sa_mask);
    sigaction(kSignals[k], &action, &g_previous[k]);
  }
#if defined(__SANITIZE_ADDRESS__)
  __sanitizer_set_death_callback(writeCurrent);
#endif
}

void setCurrentMutant(const std::string& text) {
  g_length = 0;
  const std::size_t n = std::min(text.size(), g_text.size() - 1);
  std::memcpy(g_text.data(), text.data(), n);
  g_text[n] = '\n';
  g_length = static_cast<std::sig_atomic_t>(text.empty() ? 0 : n + 1);
}

Watchdog::Watchdog(double limitSeconds) : m_limit(limitSeconds), m_thread([this] { watch(); }) {}

Watchdog::~Watchdog() {
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_quit = true;
  }
  m_wake.notify_all();
  m_thread.join();
}

void Watchdog::start(const std::string& what) {
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_what = what;
    m_running = true;
    ++m_generation;
  }
  m_wake.notify_all();
}

void Watchdog::stop() {
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_running = false;
    ++m_generation;
  }
  m_wake.notify_all();
}

namespace {

// CPU time of this process (unit: s): a hang spins, and on a machine shared with others the
// CPU time of a mutant says more than the wall-clock time.
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

void Watchdog::watch() {
  std::unique_lock<std::mutex> lock(m_mutex);
  unsigned long watched = 0;
  double cpuStart = 0.0;
  auto wallStart = std::chrono::steady_clock::now();
  while (!m_quit) {
    if (!m_running) {
      m_wake.wait(lock);
      continue;
    }
    if (watched != m_generation) {
      watched = m_generation;
      cpuStart = processCpuSeconds();
      wallStart = std::chrono::steady_clock::now();
    }
    m_wake.wait_for(lock, std::chrono::milliseconds(200));
    if (m_quit || !m_running || watched != m_generation) continue;
    const double cpu = processCpuSeconds() - cpuStart;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    // A wall-clock limit too, far above: a mutant that waits for ever (a child that never
    // ends, a lock) spends no CPU time.
    if (cpu > m_limit || wall > kWallFactor * m_limit) {
      std::fprintf(stderr,
                   "\nfuzz: a hang: this mutant ran longer than the watchdog allows (%g s of CPU time or %g s of "
                   "wall-clock time; it took %.1f s and %.1f s):\n%s\n",
                   m_limit, kWallFactor * m_limit, cpu, wall, m_what.c_str());
      std::fflush(stderr);
      std::_Exit(1);
    }
  }
}

}  // namespace agridem_fuzz
