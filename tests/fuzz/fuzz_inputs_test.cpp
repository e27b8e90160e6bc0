// The seeded fuzzer of scenario files and meshes (docs/fuzzing.md). Mutants of the shipped
// scenarios/ and meshes/ (one per seed, std::mt19937_64), each read and checked in this process
// as `agridem check` does and, when accepted, run a few DEM steps: refused with located messages,
// or run to a finite state or a located failure; never an internal error, an unlocated message,
// a crash or a hang (the watchdog). A sample goes through the real `agridem check` too, whose
// exit code and output must agree (docs/cli.md, "Exit codes").
//
//   fuzz_inputs_test                          the campaign (AGRIDEM_FUZZ_MUTANTS mutants, in batches)
//   fuzz_inputs_test --seed N                 one mutant, told in full, its files kept
//   AGRIDEM_FUZZ_SEED=N fuzz_inputs_test      the same
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "apps/mesh_report.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/cli_run.h"
#include "tests/apps/scratch_dir.h"
#include "tests/fuzz/fuzz_campaign.h"
#include "tests/fuzz/fuzz_guard.h"

#ifndef AGRIDEM_FUZZ_MUTANTS
#define AGRIDEM_FUZZ_MUTANTS 600
#endif
#ifndef AGRIDEM_FUZZ_WATCHDOG_S
#define AGRIDEM_FUZZ_WATCHDOG_S 10
#endif

namespace agridem_fuzz {
namespace {

namespace fs = std::filesystem;

// The campaign: mutants of seeds kFirstSeed .. kFirstSeed + kMutants - 1, in kBatches tests
// (ctest runs them side by side).
constexpr int kMutants = AGRIDEM_FUZZ_MUTANTS;
constexpr int kBatches = 4;
constexpr std::uint64_t kFirstSeed = 1;
// Every kCliEvery-th mutant also through the program: about 30 of 600.
constexpr int kCliEvery = 20;
// --watchdog S: another limit (to time a mutant the watchdog stops).
double g_watchdogSeconds = AGRIDEM_FUZZ_WATCHDOG_S;

std::optional<std::uint64_t> g_replaySeed;
// --seeds A-B: the mutants of seeds A to B, a campaign of any length (to look further).
std::optional<std::pair<std::uint64_t, std::uint64_t>> g_seedRange;
// --verbose (or AGRIDEM_FUZZ_VERBOSE=1): every mutant and its verdict on stdout.
bool g_verbose = false;

std::string told(const Mutant& m) {
  std::ostringstream s;
  s << "seed " << m.seed << ": " << m.description << " (scenario " << m.scenario.filename().string()
    << "; replay: fuzz_inputs_test --seed " << m.seed << ")";
  return s.str();
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += "    " + l + "\n";
  return out;
}

// What `agridem check` must print and return for a mutant judged in-process; empty output: not
// compared (a verdict that is a bug already failed).
std::pair<int, std::string> expectedCli(const Verdict& v) {
  if (v.outcome == Outcome::Refused) {
    std::string out;
    for (const std::string& p : v.messages) out += p + "\n";
    out += std::to_string(v.messages.size()) + (v.messages.size() == 1 ? " problem" : " problems") +
           " found; nothing was run\n";
    return {app::kExitInvalidInput, out};
  }
  if (v.outcome == Outcome::Ran || v.outcome == Outcome::RunFailed) return {app::kExitOk, v.checkOutput};
  return {-1, ""};
}

struct Tally {
  int refused = 0, ran = 0, runFailed = 0, bad = 0, cli = 0;
};

// One mutant judged; false (and a test failure naming it) when it broke a rule.
bool judge(FuzzWorkspace& ws, std::uint64_t seed, Watchdog& watchdog, bool throughCli, Tally& tally,
           bool tell = false) {
  const Mutant m = ws.make(seed);
  const std::string text = told(m);
  setCurrentMutant(text);
  watchdog.start(text);
  MutantRunOptions options;
  options.outputDir = ws.root() / "out";
  const Verdict v = runMutant(m, ws.root(), options);
  // A mutated mesh as `agridem mesh` reads it: any problem is a message (exit 3), never a crash.
  if (const fs::path target = m.target; target.extension() == ".stl" || target.extension() == ".obj") {
    try {
      (void)app::describeMesh((ws.root() / m.target).string(), 0.001, 7850.0);
    } catch (const std::exception&) {
    }
  }
  bool ok = v.outcome != Outcome::Bad;
  if (!ok) ADD_FAILURE() << text << "\n  at " << v.stage << ": " << v.why << "\n  messages:\n" << joined(v.messages);
  if (ok && throughCli) {
    const auto [code, output] = expectedCli(v);
    const agridem_test::CliResult r = agridem_test::runProgram(AGRIDEM_CLI, "check " + m.scenario.string());
    ++tally.cli;
    if (r.exitCode != code || r.output != output) {
      ok = false;
      ADD_FAILURE() << text << "\n  `agridem check` disagrees with the in-process verdict (" << outcomeName(v.outcome)
                    << "): exit code " << r.exitCode << " (expected " << code << "), output:\n"
                    << r.output << "\n  expected:\n" << output;
    }
  }
  watchdog.stop();
  setCurrentMutant("");
  switch (v.outcome) {
    case Outcome::Refused: ++tally.refused; break;
    case Outcome::Ran: ++tally.ran; break;
    case Outcome::RunFailed: ++tally.runFailed; break;
    case Outcome::Bad: ++tally.bad; break;
  }
  if (tell || g_verbose)
    std::cout << text << "\n  " << outcomeName(v.outcome) << " at " << v.stage << (v.why.empty() ? "" : ": " + v.why)
              << "\n  messages:\n" << joined(v.messages);
  return ok;
}

class FuzzBatch : public testing::TestWithParam<int> {};

TEST_P(FuzzBatch, EachMutantRefusedLocatedOrRunsFinite) {
  const int batch = GetParam();
  const agridem_test::ScratchDir scratch("agridem_fuzz_" + std::to_string(batch));
  FuzzWorkspace ws(AGRIDEM_SOURCE_DIR, scratch.path());
  ASSERT_GE(ws.bases().size(), 5u);  // the shipped scenarios, read
  Watchdog watchdog(g_watchdogSeconds);
  Tally tally;
  const int first = batch * kMutants / kBatches, last = (batch + 1) * kMutants / kBatches;
  const auto start = std::chrono::steady_clock::now();
  for (int i = first; i < last; ++i) judge(ws, kFirstSeed + static_cast<std::uint64_t>(i), watchdog, i % kCliEvery == 0, tally);
  ws.restore();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "batch " << batch << ": " << last - first << " mutants (seeds " << kFirstSeed + static_cast<std::uint64_t>(first)
            << " to " << kFirstSeed + static_cast<std::uint64_t>(last - 1) << ") in " << seconds << " s: " << tally.refused
            << " refused, " << tally.ran << " ran, " << tally.runFailed << " run failed, " << tally.bad << " bad; "
            << tally.cli << " also through agridem check\n";
  // A campaign whose mutants all end one way tests one way only: both must be seen.
  EXPECT_GT(tally.refused, (last - first) / 4);
  EXPECT_GT(tally.ran + tally.runFailed, (last - first) / 20);
}

INSTANTIATE_TEST_SUITE_P(Campaign, FuzzBatch, testing::Range(0, kBatches));

// The scratch copy builds no specimen finer than the study's radius (fuzz_campaign.h says why):
// only the number of `sphere_radius: X mm` changes, and only when finer.
TEST(FuzzWorkspace, FinerSpecimensAreBuiltAtTheStudysRadiusAndTheRestIsKept) {
  EXPECT_EQ(coarsenedForFuzzing("specimen:\n  sphere_radius: 0.644058 mm     # calibrated: 1/4\n  seed: 0\n"),
            "specimen:\n  sphere_radius: 2.57623 mm     # calibrated: 1/4\n  seed: 0\n");
  EXPECT_EQ(coarsenedForFuzzing("sphere_radius: 1e-1 mm\n"), "sphere_radius: 2.57623 mm\n");
  for (const char* kept : {"sphere_radius: 2.57623 mm\n", "sphere_radius: 3 mm\n", "sphere_radius: 0.0006 m\n",
                           "sphere_radius: 0.5 mmm\n", "radius: 0.5 mm\n"})
    EXPECT_EQ(coarsenedForFuzzing(kept), kept);

  const agridem_test::ScratchDir scratch("agridem_fuzz_coarse");
  const FuzzWorkspace ws(AGRIDEM_SOURCE_DIR, scratch.path());
  const app::ScenarioDef shipped = app::loadScenario(AGRIDEM_SOURCE_DIR "/scenarios/charpy_cutting_calibrated.yaml");
  const app::ScenarioDef copy = app::loadScenario((ws.root() / "scenarios" / "charpy_cutting_calibrated.yaml").string());
  EXPECT_LT(shipped.specimen.sphereRadius, 1e-3);  // the calibrated set's 0.644 mm (else this test tests nothing)
  EXPECT_DOUBLE_EQ(copy.specimen.sphereRadius, 2.57623e-3);
  EXPECT_TRUE(copy.specimen.tissueRule);  // the rest of the calibrated set as shipped
  EXPECT_EQ(copy.bonds.strengthScaleFactor, shipped.bonds.strengthScaleFactor);
  EXPECT_EQ(copy.bondTypes.size(), shipped.bondTypes.size());
}

// One mutant (--seed N or AGRIDEM_FUZZ_SEED=N), told in full; its scratch copy is kept.
TEST(FuzzReplay, SeedRange) {
  if (!g_seedRange) GTEST_SKIP() << "no --seeds A-B given";
  const agridem_test::ScratchDir scratch("agridem_fuzz_range");
  FuzzWorkspace ws(AGRIDEM_SOURCE_DIR, scratch.path());
  Watchdog watchdog(g_watchdogSeconds);
  Tally tally;
  for (std::uint64_t seed = g_seedRange->first; seed <= g_seedRange->second; ++seed)
    judge(ws, seed, watchdog, false, tally);
  ws.restore();
  std::cout << tally.refused << " refused, " << tally.ran << " ran, " << tally.runFailed << " run failed, " << tally.bad
            << " bad\n";
}

TEST(FuzzReplay, OneSeed) {
  if (!g_replaySeed) GTEST_SKIP() << "no --seed N (or AGRIDEM_FUZZ_SEED=N) given";
  const fs::path root = fs::path(testing::TempDir()) / ("agridem_fuzz_replay_" + std::to_string(*g_replaySeed));
  fs::remove_all(root);
  FuzzWorkspace ws(AGRIDEM_SOURCE_DIR, root);
  Watchdog watchdog(g_watchdogSeconds);
  Tally tally;
  judge(ws, *g_replaySeed, watchdog, true, tally, true);
  std::cout << "the mutant stays in " << root.string() << " (its files as mutated)\n";
}

}  // namespace
}  // namespace agridem_fuzz

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--verbose") agridem_fuzz::g_verbose = true;
    if (i + 1 == argc) continue;
    if (arg == "--watchdog") agridem_fuzz::g_watchdogSeconds = std::stod(argv[i + 1]);
    if (arg == "--seed") agridem_fuzz::g_replaySeed = std::stoull(argv[i + 1]);
    if (const std::string range = argv[i + 1]; arg == "--seeds" && range.find('-') != std::string::npos)
      agridem_fuzz::g_seedRange = {std::stoull(range.substr(0, range.find('-'))), std::stoull(range.substr(range.find('-') + 1))};
  }
  if (const char* env = std::getenv("AGRIDEM_FUZZ_VERBOSE"); env != nullptr && std::string(env) == "1")
    agridem_fuzz::g_verbose = true;
  if (agridem_fuzz::g_seedRange) GTEST_FLAG_SET(filter, "FuzzReplay.*");
  if (const char* env = std::getenv("AGRIDEM_FUZZ_SEED"); env != nullptr && *env != '\0' && !agridem_fuzz::g_replaySeed)
    agridem_fuzz::g_replaySeed = std::stoull(env);
  if (agridem_fuzz::g_replaySeed) GTEST_FLAG_SET(filter, "FuzzReplay.*");
  agridem_fuzz::installCrashReport();
  return RUN_ALL_TESTS();
}
