// What the fuzz test says when a mutant takes the whole process down: a crash (a signal, a
// sanitizer's report) or a hang past the watchdog. Either ends the test process, so the mutant
// being run is written to stderr first, with its seed, to be replayed with --seed.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace agridem_fuzz {

/// Installs the crash handlers (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, and the sanitizers'
/// death callback) that print the current mutant; the handlers before them run after.
void installCrashReport();

/// The text the crash handlers print (the mutant being run); empty: none.
void setCurrentMutant(const std::string& text);

/// A thread that ends the process with the current mutant's text when a mutant runs longer
/// than its limit (a hang: a loop that never ends, a run far too long for its few steps): more
/// than `limitSeconds` of the process's CPU time, or kWallFactor times that of wall-clock time.
class Watchdog {
 public:
  static constexpr double kWallFactor = 6.0;
  explicit Watchdog(double limitSeconds);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// A mutant starts (the limit counts from now) / has ended.
  void start(const std::string& what);
  void stop();

 private:
  void watch();

  double m_limit;
  std::mutex m_mutex;
  std::condition_variable m_wake;
  bool m_running = false;
  bool m_quit = false;
  unsigned long m_generation = 0;
  std::string m_what;
  std::thread m_thread;
};

}  // namespace agridem_fuzz
