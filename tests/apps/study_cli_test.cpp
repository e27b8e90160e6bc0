// agridem sweep and agridem calibrate end to end on studies/hertz_impact.yaml, a sphere striking
// a steel floor whose peak force is Hertz's closed form: every row of the table against that
// form, the same table with --jobs 1, --jobs 2 and mpirun -np 2, a resumed sweep runs only what
// did not finish, and a calibration recovers the density that gives a measured peak force.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <thread>

#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kCli = AGRIDEM_CLI;
const std::string kStudies = std::string(AGRIDEM_SOURCE_DIR) + "/studies";

struct Result {
  int exitCode = -1;
  std::string output;
};

Result runCommand(const std::string& command) {
  Result r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The process id in the name: several builds' suites may run on one machine at once.
fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / (name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::istringstream s(line);
    for (std::string x; std::getline(s, x, ',');) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

// The table without its wall-time column: what must not depend on how the cases were run.
std::string tableWithoutWallTimes(const fs::path& p) {
  const auto rows = readCsv(p);
  if (rows.empty()) return "";
  const auto wall = std::find(rows[0].begin(), rows[0].end(), "wall_time_s") - rows[0].begin();
  std::string out;
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i)
      if (static_cast<long>(i) != wall) out += r[i] + ",";
    out += "\n";
  }
  return out;
}

// Hertz's elastic impact of studies/hertz_impact.yaml's sphere (R = 2.5 mm, E = 25 MPa,
// nu = 0.25) on its steel floor (E = 210 GPa, nu = 0.3): F_max = 4/3 E* sqrt(R) d^(3/2),
// d = (15 m v^2 / (16 E* sqrt(R)))^(2/5) (docs/verification.md, "The closed forms").
double hertzPeakForce(double density, double speed) {
  const double radius = 2.5e-3;
  const double effYoungs = 1.0 / ((1.0 - 0.25 * 0.25) / 25e6 + (1.0 - 0.3 * 0.3) / 210e9);
  const double mass = density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double overlap = std::pow(15.0 * mass * speed * speed / (16.0 * effYoungs * std::sqrt(radius)), 0.4);
  return 4.0 / 3.0 * effYoungs * std::sqrt(radius) * std::pow(overlap, 1.5);
}

size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<size_t>(it - header.begin());
}

std::string sweepCommand(const fs::path& out, const std::string& extra,
                         const std::string& study = kStudies + "/hertz_impact_sweep.yaml") {
  return kCli + " sweep " + study + " -o " + out.string() + " -q " + extra;
}

// Four cases of the Hertz study (two speeds, two densities), for the runs that compare tables.
std::string smallStudy() {
  const fs::path file = fs::path(testing::TempDir()) / "agridem_sweep_small.yaml";
  std::ofstream(file) << "scenario: " << kStudies << "/hertz_impact.yaml\n"
                      << "vary:\n  specimen.particles[0].velocity[2]: [-0.5 m/s, -2 m/s]\n"
                      << "  materials.ball.density: {from: 1000 kg/m^3, to: 4000 kg/m^3, scale: log}\n"
                      << "design: {kind: grid, points: 2}\noutputs: [peak_force_N, steps]\n";
  return file.string();
}

TEST(Sweep, EveryRowIsHertzAndTheTableIsTheSameWithAnyJobs) {
  const fs::path hertz = freshDir("agridem_sweep_hertz"), two = freshDir("agridem_sweep_jobs2");
  const Result r1 = runCommand(sweepCommand(hertz, "--jobs 2"));
  ASSERT_EQ(r1.exitCode, kExitOk) << r1.output;
  const auto rows = readCsv(hertz / "results.csv");
  ASSERT_EQ(rows.size(), 10u) << r1.output;  // header + 3 speeds x 3 densities
  const size_t v = column(rows[0], "specimen.particles[0].velocity[2] [m/s]");
  const size_t rho = column(rows[0], "materials.ball.density [kg/m^3]");
  const size_t force = column(rows[0], "peak_force_N");
  const size_t status = column(rows[0], "status");
  for (size_t i = 1; i < rows.size(); ++i) {
    const double speed = -std::stod(rows[i][v]), density = std::stod(rows[i][rho]);
    EXPECT_EQ(rows[i][status], "completed");
    // The peak is sampled every step, about 60 steps per contact: within 0.2 % of Hertz.
    EXPECT_NEAR(std::stod(rows[i][force]) / hertzPeakForce(density, speed), 1.0, 2e-3)
        << "case " << rows[i][0] << ": v = " << speed << " m/s, rho = " << density << " kg/m^3";
  }
  // The plots: each output against each key; against the density one line per speed, a point
  // per case.
  std::ostringstream svg;
  svg << std::ifstream(hertz / "plots/peak_force_N__vs__materials.ball.density_kg_m_3.svg").rdbuf();
  size_t circles = 0, lines = 0;
  for (size_t at = svg.str().find("<circle"); at != std::string::npos; at = svg.str().find("<circle", at + 1)) ++circles;
  for (size_t at = svg.str().find("<polyline"); at != std::string::npos; at = svg.str().find("<polyline", at + 1)) ++lines;
  EXPECT_EQ(circles, 9u);
  EXPECT_EQ(lines, 3u);
  EXPECT_TRUE(fs::exists(hertz / "plots/steps__vs__specimen.particles_0_.velocity_2_m_s.svg"));
  // results.h5 holds the same numbers, one dataset per column ('/' of a unit written " per ").
  const std::vector<double> h5Force = readResultSeries((hertz / "results.h5").string(), "/results/peak_force_N");
  const std::vector<double> h5Density =
      readResultSeries((hertz / "results.h5").string(), "/results/materials.ball.density [kg per m^3]");
  ASSERT_EQ(h5Force.size(), 9u);
  ASSERT_EQ(h5Density.size(), 9u);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(h5Force[i - 1], std::stod(rows[i][force]));
    EXPECT_EQ(h5Density[i - 1], std::stod(rows[i][rho]));
  }
  EXPECT_TRUE(fs::exists(hertz / "cases/1/summary.json"));
  EXPECT_TRUE(fs::exists(hertz / "cases/9/hertz_impact.h5"));


  // The same (smaller) study with --jobs 1, --jobs 2 and two MPI ranks: the same table.
  const std::string small = smallStudy();
  const fs::path small1 = freshDir("agridem_sweep_small1");
  const Result s1 = runCommand(sweepCommand(small1, "--jobs 1", small));
  ASSERT_EQ(s1.exitCode, kExitOk) << s1.output;
  ASSERT_EQ(readCsv(small1 / "results.csv").size(), 5u);
  const Result r2 = runCommand(sweepCommand(two, "--jobs 2", small));
  ASSERT_EQ(r2.exitCode, kExitOk) << r2.output;
  EXPECT_EQ(tableWithoutWallTimes(small1 / "results.csv"), tableWithoutWallTimes(two / "results.csv"));

#if defined(AGRIDEM_HAVE_MPI) && defined(AGRIDEM_MPIEXEC)
  const fs::path mpi = freshDir("agridem_sweep_mpi2");
  // CI runs as root; two ranks on any machine. Under AddressSanitizer (CI's second build) the
  // ranks' leak check is off: Open MPI leaves its own allocations at MPI_Finalize in components
  // it has unloaded, which LeakSanitizer reports without a name to suppress them by. The same
  // sweep code is leak-checked in the --jobs runs above; the other checks stay on.
  const char* lsan = std::getenv("LSAN_OPTIONS");
  const std::string launcher = "LSAN_OPTIONS='" + std::string(lsan ? std::string(lsan) + ":" : "") + "detect_leaks=0' " +
                               std::string(AGRIDEM_MPIEXEC) + (geteuid() == 0 ? " --allow-run-as-root" : "") +
                               " --oversubscribe -np 2 ";
  const Result r3 = runCommand(launcher + sweepCommand(mpi, "", small));
  ASSERT_EQ(r3.exitCode, kExitOk) << r3.output;
  EXPECT_NE(r3.output.find("1 MPI worker rank"), std::string::npos) << r3.output;
  EXPECT_EQ(tableWithoutWallTimes(small1 / "results.csv"), tableWithoutWallTimes(mpi / "results.csv"));
#else
  GTEST_SKIP() << "built without MPI: the mpirun table is not checked";
#endif
}

TEST(Sweep, ResumedRunsOnlyWhatDidNotFinish) {
  const fs::path out = freshDir("agridem_sweep_resume");
  const std::string small = smallStudy();
  ASSERT_EQ(runCommand(sweepCommand(out, "--jobs 2", small)).exitCode, kExitOk);
  const std::string table = tableWithoutWallTimes(out / "results.csv");
  // Case 2 as if interrupted (no done marker), case 3's folder gone; the others are kept.
  fs::remove(out / "cases/2/case_done.txt");
  fs::remove_all(out / "cases/3");
  const auto before = fs::last_write_time(out / "cases/1/summary.json");
  const Result again = runCommand(sweepCommand(out, "--jobs 2", small));
  ASSERT_EQ(again.exitCode, kExitOk) << again.output;
  EXPECT_NE(again.output.find("4 cases, 2 finished before; running 2"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(out / "cases/1/summary.json"), before);
  EXPECT_EQ(tableWithoutWallTimes(out / "results.csv"), table);
}

// Starts `agridem <command> STUDY -o DIR --jobs 1` with its output into `log`, waits until
// `ready()` (or 60 s), sends SIGINT (Ctrl-C) and returns the exit status and the output.
template <class Ready>
Result interruptWhen(const std::string& command, const std::string& study, const fs::path& out, Ready ready) {
  const fs::path log = out.string() + ".log";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    const std::string dir = out.string();
    execl(kCli.c_str(), kCli.c_str(), command.c_str(), study.c_str(), "-o", dir.c_str(), "--jobs", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  Result r;
  if (pid < 0) return r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  r.output = text.str();
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(Sweep, CtrlCKeepsWhatFinishedAndTheNextStartRunsTheRest) {
  const fs::path out = freshDir("agridem_sweep_interrupt");
  // One case at a time; Ctrl-C as soon as the first case has finished.
  const Result r = interruptWhen("sweep", kStudies + "/hertz_impact_sweep.yaml", out,
                                 [&] { return fs::exists(out / "cases/1/case_done.txt"); });
  const std::string& output = r.output;
  EXPECT_EQ(r.exitCode, kExitInterrupted) << output;
  EXPECT_NE(output.find("interrupted: "), std::string::npos) << output;
  const size_t kept = readCsv(out / "results.csv").size() - 1;
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, 9u);
  const Result again = runCommand(sweepCommand(out, "--jobs 2"));
  ASSERT_EQ(again.exitCode, kExitOk) << again.output;
  // The case that was running when Ctrl-C came stopped with its output ("interrupted") and
  // runs again; those that had finished do not.
  size_t finished = 0;
  for (int c = 1; c <= 9; ++c) finished += fs::exists(out / ("cases/" + std::to_string(c)) / "case_done.txt") ? 1 : 0;
  EXPECT_EQ(finished, 9u);
  EXPECT_NE(again.output.find("9 cases, "), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("9 cases, 0 finished before"), std::string::npos) << again.output;
  const auto rows = readCsv(out / "results.csv");
  ASSERT_EQ(rows.size(), 10u);
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(rows[i][column(rows[0], "status")], "completed") << rows[i][0];
}

TEST(Sweep, InvalidCaseRunsNothing) {
  const fs::path dir = freshDir("agridem_sweep_invalid");
  fs::create_directories(dir);
  std::ofstream(dir / "study.yaml") << "scenario: " << kStudies << "/hertz_impact.yaml\n"
                                    << "vary:\n  solver.durration: [1 ms, 2 ms]\n";
  const Result r = runCommand(kCli + " sweep " + (dir / "study.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find("case 1: " + (dir / "study.yaml").string() +
                          ":3: solver.durration: unknown key (did you mean \"duration\"?)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

#if defined(AGRIDEM_HAVE_NLOPT)
TEST(Calibrate, RecoversTheDensityOfAMeasuredPeakForce) {
  const fs::path out = freshDir("agridem_calibrate");
  fs::create_directories(out);
  // The measured force of a 1900 kg/m^3 sphere at 1 m/s; the search starts at 900 kg/m^3.
  const double target = hertzPeakForce(1900.0, 1.0);
  std::ostringstream study;
  study << std::setprecision(17) << "scenario: " << kStudies << "/hertz_impact.yaml\n"
        << "vary:\n  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3, scale: log, start: 900 kg/m^3}\n"
        << "targets:\n  peak_force_N: {value: " << target << " N}\n"
        << "outputs: [peak_force_N]\n"
        << "calibrate: {start_samples: 2, max_evaluations: 30, tolerance: 2e-4}\n";
  std::ofstream(out / "study.yaml") << study.str();
  const Result r = runCommand(kCli + " calibrate " + (out / "study.yaml").string() + " -o " + (out / "run").string() +
                              " --jobs 2 -q");
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("stopped: tolerance reached"), std::string::npos) << r.output;
  // best.yaml is a fragment: included after the base scenario it is the fitted scenario.
  std::ofstream(out / "fitted.yaml") << "include: [" << kStudies << "/hertz_impact.yaml, run/best.yaml]\n";
  const ScenarioDef fitted = loadScenario((out / "fitted.yaml").string());
  const double density = fitted.materials[static_cast<size_t>(fitted.materialIndex("ball"))].density;
  // F ~ rho^(3/5): a force within 0.02 % (the tolerance) is a density within 0.05 %.
  EXPECT_NEAR(density / 1900.0, 1.0, 5e-4) << r.output;
  const auto rows = readCsv(out / "run/results.csv");
  ASSERT_GE(rows.size(), 4u);
  EXPECT_EQ(rows[0].back(), "objective");
  EXPECT_LE(rows.size() - 1, 30u);
  EXPECT_TRUE(fs::exists(out / "run/convergence.csv"));
  EXPECT_TRUE(fs::exists(out / "run/plots/convergence.svg"));
}

// Replicates: every point the search asks for is run at each value of the replicate key (here
// two impact speeds), and the target is the mean of their peak forces. The density that gives
// the mean of Hertz's forces at 0.5 and 2 m/s is found; a fit to either speed alone would give
// another (F ~ rho^(3/5) v^(6/5)).
TEST(Calibrate, ReplicatesFitTheMeanOfTheirCases) {
  const fs::path out = freshDir("agridem_calibrate_replicates");
  fs::create_directories(out);
  const double target = 0.5 * (hertzPeakForce(1900.0, 0.5) + hertzPeakForce(1900.0, 2.0));
  std::ostringstream study;
  study << std::setprecision(17) << "scenario: " << kStudies << "/hertz_impact.yaml\n"
        << "vary:\n  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3, scale: log, start: 900 kg/m^3}\n"
        << "replicates:\n  specimen.particles[0].velocity[2]: [-0.5 m/s, -2 m/s]\n"
        << "targets:\n  peak_force_N: {value: " << target << " N}\n"
        << "outputs: [peak_force_N]\n"
        << "calibrate: {start_samples: 0, max_evaluations: 30, tolerance: 2e-4}\n";
  std::ofstream(out / "study.yaml") << study.str();
  const Result r = runCommand(kCli + " calibrate " + (out / "study.yaml").string() + " -o " + (out / "run").string() +
                              " --jobs 2");
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("each the mean of 2 replicates"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopped: tolerance reached"), std::string::npos) << r.output;
  std::ofstream(out / "fitted.yaml") << "include: [" << kStudies << "/hertz_impact.yaml, run/best.yaml]\n";
  const ScenarioDef fitted = loadScenario((out / "fitted.yaml").string());
  EXPECT_NEAR(fitted.materials[static_cast<size_t>(fitted.materialIndex("ball"))].density / 1900.0, 1.0, 5e-4) << r.output;
  // best.yaml holds the searched key only: the speeds stay the base scenario's.
  const std::string bestText = agridem_test::readText(out / "run/best.yaml");
  EXPECT_EQ(bestText.find("velocity"), std::string::npos) << bestText;
  // Two cases an evaluation, in pairs, each pair with one objective; one convergence row an evaluation.
  const auto rows = readCsv(out / "run/results.csv");
  ASSERT_GE(rows.size(), 5u);
  const size_t speed = column(rows[0], "specimen.particles[0].velocity[2] [m/s]"), objective = column(rows[0], "objective");
  ASSERT_EQ((rows.size() - 1) % 2, 0u);
  for (size_t i = 1; i + 1 < rows.size(); i += 2) {
    EXPECT_EQ(std::stod(rows[i][speed]), -0.5) << i;
    EXPECT_EQ(std::stod(rows[i + 1][speed]), -2.0) << i;
    EXPECT_EQ(rows[i][objective], rows[i + 1][objective]) << i;
  }
  EXPECT_EQ(readCsv(out / "run/convergence.csv").size() - 1, (rows.size() - 1) / 2);
}

TEST(Calibrate, AReplicateKeyMustBeAListAndNotASearchedKey) {
  const fs::path out = freshDir("agridem_calibrate_replicates_bad");
  fs::create_directories(out);
  std::ofstream(out / "study.yaml") << "scenario: " << kStudies << "/hertz_impact.yaml\n"
                                    << "vary:\n  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3}\n"
                                    << "replicates:\n  materials.ball.density: [1000 kg/m^3]\n"
                                    << "  specimen.particles[0].velocity[2]: {from: -2 m/s, to: -1 m/s}\n"
                                    << "targets:\n  peak_force_N: {value: 1.5 N}\n";
  const Result r = runCommand(kCli + " calibrate " + (out / "study.yaml").string() + " -o " + (out / "run").string() + " -q");
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find("study.yaml:5: replicates.materials.ball.density"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is also a searched key of `vary`"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("study.yaml:6: replicates.specimen.particles[0].velocity[2]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("must be a list of values"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "run" / "results.csv"));
}

TEST(Calibrate, CtrlCKeepsTheBestSoFar) {
  const fs::path dir = freshDir("agridem_calibrate_interrupt");
  fs::create_directories(dir);
  // A tolerance no run reaches: only Ctrl-C (after three evaluations) ends it.
  std::ofstream(dir / "study.yaml") << "scenario: " << kStudies << "/hertz_impact.yaml\n"
                                    << "vary:\n  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3, start: 900 kg/m^3}\n"
                                    << "targets:\n  peak_force_N: {value: 1.5 N}\noutputs: [peak_force_N]\n"
                                    << "calibrate: {start_samples: 0, max_evaluations: 200, tolerance: 1e-15}\n";
  const fs::path out = dir / "run";
  const Result r = interruptWhen("calibrate", (dir / "study.yaml").string(), out,
                                 [&] { return readCsv(out / "convergence.csv").size() >= 4; });
  EXPECT_EQ(r.exitCode, kExitInterrupted) << r.output;
  EXPECT_NE(r.output.find("stopped: interrupted"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "best.yaml"));
  const size_t evaluations = readCsv(out / "results.csv").size() - 1;
  EXPECT_GE(evaluations, 3u);
  EXPECT_LT(evaluations, 200u);
}

TEST(Calibrate, FitsACurve) {
  // studies/free_fall.yaml: a sphere (R = 2.5 mm) falls from rest; its kinetic energy is
  // 1/2 m (g t)^2. The "measured" curve is that of a 1500 kg/m^3 sphere at four times; the run's
  // curve CSV (time_s, particle_kinetic_J every 0.5 ms) is interpolated at them, which are rows of it.
  const fs::path out = freshDir("agridem_calibrate_curve");
  fs::create_directories(out);
  const double mass = 1500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(2.5e-3, 3);
  std::ofstream csv(out / "measured.csv");
  csv << std::setprecision(17) << "time_s,particle_kinetic_J\n";
  for (double t : {0.01, 0.02, 0.03, 0.04}) csv << t << "," << 0.5 * mass * (9.81 * t) * (9.81 * t) << "\n";
  csv.close();
  std::ofstream(out / "study.yaml") << "scenario: " << kStudies << "/free_fall.yaml\n"
                                    << "vary:\n  materials.ball.density: {from: 500 kg/m^3, to: 5000 kg/m^3, scale: log, start: 3000 kg/m^3}\n"
                                    << "targets:\n  particle_kinetic_J: {curve: measured.csv, x: time_s}\n"
                                    << "outputs: [simulated_time_s]\n"
                                    << "calibrate: {start_samples: 0, max_evaluations: 30, tolerance: 1e-4}\n";
  const Result r = runCommand(kCli + " calibrate " + (out / "study.yaml").string() + " -o " + (out / "run").string() + " -q");
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("stopped: tolerance reached"), std::string::npos) << r.output;
  std::ofstream(out / "fitted.yaml") << "include: [" << kStudies << "/free_fall.yaml, run/best.yaml]\n";
  const ScenarioDef fitted = loadScenario((out / "fitted.yaml").string());
  // E ~ rho: an RMS error below 1e-4 is a density within 1e-4 (the measured times are rows of
  // the run's curve, so its interpolation adds nothing but the CSV's 10 digits).
  EXPECT_NEAR(fitted.materials[0].density / 1500.0, 1.0, 2e-4) << r.output;
}
#endif

}  // namespace
}  // namespace app
