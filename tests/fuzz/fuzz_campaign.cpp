// The scratch copy, the mutants put in place in it, and one mutant read, checked and run.
#include "tests/fuzz/fuzz_campaign.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "coupling/simulation.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace agridem_fuzz {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("fuzz: cannot read " + file.string());
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

}  // namespace

std::string coarsenedForFuzzing(const std::string& yamlText) {
  // `sphere_radius: <number> mm` as the shipped files write it; any other spelling is kept.
  // (Parsed by hand: GCC 12's <regex> trips -Wmaybe-uninitialized in the sanitizer build.)
  static const std::string key = "sphere_radius:";
  auto isBlank = [](char c) { return c == ' ' || c == '\t'; };
  auto isDigit = [](char c) { return c >= '0' && c <= '9'; };
  std::string out;
  size_t from = 0;
  for (size_t at = yamlText.find(key); at != std::string::npos; at = yamlText.find(key, at + 1)) {
    size_t begin = at + key.size();
    while (begin < yamlText.size() && isBlank(yamlText[begin])) ++begin;
    size_t end = begin;  // digits [. digits] [e [+-] digits]
    while (end < yamlText.size() && isDigit(yamlText[end])) ++end;
    if (end == begin) continue;
    if (end < yamlText.size() && yamlText[end] == '.')
      for (++end; end < yamlText.size() && isDigit(yamlText[end]);) ++end;
    if (end < yamlText.size() && (yamlText[end] == 'e' || yamlText[end] == 'E')) {
      size_t e = end + 1;
      if (e < yamlText.size() && (yamlText[e] == '+' || yamlText[e] == '-')) ++e;
      if (e < yamlText.size() && isDigit(yamlText[e])) {
        while (e < yamlText.size() && isDigit(yamlText[e])) ++e;
        end = e;
      }
    }
    size_t unit = end;
    while (unit < yamlText.size() && isBlank(yamlText[unit])) ++unit;
    const bool mm = yamlText.compare(unit, 2, "mm") == 0 &&
                    (unit + 2 == yamlText.size() || !std::isalnum(static_cast<unsigned char>(yamlText[unit + 2])));
    if (!mm || !(std::stod(yamlText.substr(begin, end - begin)) < std::stod(kFuzzFinestSphereRadiusMm))) continue;
    out.append(yamlText, from, begin - from);
    out += kFuzzFinestSphereRadiusMm;
    from = end;
  }
  out.append(yamlText, from, std::string::npos);
  return out;
}

namespace {

template <typename T>
const T& pick(const std::vector<T>& items, std::mt19937_64& rng) {
  return items[std::uniform_int_distribution<std::size_t>(0, items.size() - 1)(rng)];
}

// The first non-finite number of the state after a step (particles, machine bodies), or "".
std::string firstNonFinite(const coupling::Simulation& sim) {
  const dem::World& w = sim.world();
  for (int i = 0; i < w.particleCount(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!w.positions()[k].allFinite() || !w.velocities()[k].allFinite() || !w.angularVelocities()[k].allFinite())
      return "particle " + std::to_string(i);
  }
  const machine::Machine& m = sim.machine();
  for (int b = 0; b < m.bodyCount(); ++b)
    if (!m.centerOfMass(b).allFinite() || !m.linearVelocity(b).allFinite() || !m.angularVelocity(b).allFinite())
      return "body " + m.bodyName(b);
  return "";
}

Verdict refusedWith(const std::vector<std::string>& problems, const std::string& stage, const fs::path& root,
                    const fs::path& mainFile) {
  Verdict v;
  v.stage = stage;
  v.messages = problems;
  if (problems.empty()) {
    v.why = "refused with no message";
    return v;
  }
  for (const std::string& p : problems)
    if (const std::string reason = unlocatedReason(p, root, mainFile); !reason.empty()) {
      v.why = "unlocated message (" + reason + "): " + p;
      return v;
    }
  v.outcome = Outcome::Refused;
  return v;
}

Verdict internalError(const std::string& stage, const std::string& what) {
  Verdict v;
  v.stage = stage;
  v.why = "an exception the program reports as `internal error` (exit code 1): " + what;
  v.messages = {what};
  return v;
}

}  // namespace

FuzzWorkspace::FuzzWorkspace(const fs::path& sourceDir, const fs::path& root) : m_root(root) {
  for (const char* folder : {"scenarios", "meshes"}) {
    for (const auto& entry : fs::recursive_directory_iterator(sourceDir / folder)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext != ".yaml" && ext != ".stl" && ext != ".obj") continue;
      const fs::path to = root / fs::relative(entry.path(), sourceDir);
      fs::create_directories(to.parent_path());
      const std::string bytes = ext == ".yaml" ? coarsenedForFuzzing(readBytes(entry.path())) : readBytes(entry.path());
      write(to, bytes);
      m_originals[to] = bytes;
      if (ext != ".yaml") m_allMeshes.push_back(to);
    }
  }
  std::sort(m_allMeshes.begin(), m_allMeshes.end());
  // What a mutated `mesh:` may name, relative to the scenario files: a missing file, folders,
  // an empty file, a mutated mesh (written when named), an open mesh, a mesh of another part.
  write(root / "scenarios" / "empty.stl", "");
  m_originals[root / "scenarios" / "empty.stl"] = "";
  m_meshTargets.paths = {"nowhere.stl", ".", "../meshes", "empty.stl", "fuzzed.stl", "fuzzed.obj",
                         "meshes/tray.stl", "../meshes/charpy_blade.stl", "../meshes/example_blade_inch.obj", "/"};
  std::vector<fs::path> mains;
  for (const auto& entry : fs::directory_iterator(root / "scenarios"))
    if (entry.path().extension() == ".yaml") mains.push_back(entry.path());
  std::sort(mains.begin(), mains.end());
  for (const fs::path& main : mains) {
    BaseScenario base;
    base.main = main;
    try {
      const app::ScenarioDef def = app::loadScenario(main.string());
      for (const auto& [file, text] : def.sources) base.files.push_back(fs::path(file).lexically_normal());
      for (const app::PartSpec& part : def.parts)
        for (const app::PartMeshSpec& mesh : part.meshes)
          if (std::find(base.meshes.begin(), base.meshes.end(), fs::path(mesh.file)) == base.meshes.end())
            base.meshes.emplace_back(mesh.file);
    } catch (const app::ScenarioError&) {
      continue;  // a fragment (maize_internode.yaml): mutated as the include of those that run
    }
    m_bases.push_back(base);
  }
}

void FuzzWorkspace::write(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + file.string());
}

std::string FuzzWorkspace::mutateOneMesh(std::mt19937_64& rng, const fs::path& source, const fs::path& destination,
                                         std::string& description) {
  const std::string& original = m_originals.at(source);
  const MeshFormat format = meshFormatOf(source.string(), original);
  std::string what;
  std::string bytes = mutateMesh(original, format, rng, what);
  description = fs::relative(destination, m_root).string() + " from " + fs::relative(source, m_root).string() + ": " + what;
  if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) {  // now and then a second mutation on top
    bytes = mutateMesh(bytes, format, rng, what);
    description += "; " + what;
  }
  return bytes;
}

Mutant FuzzWorkspace::make(std::uint64_t seed) {
  restore();
  std::mt19937_64 rng(seed);
  Mutant m;
  m.seed = seed;
  std::vector<const BaseScenario*> withMeshes;
  for (const BaseScenario& b : m_bases)
    if (!b.meshes.empty()) withMeshes.push_back(&b);
  const bool meshMutant = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < 0.2 && !withMeshes.empty();
  if (meshMutant) {
    const BaseScenario& base = *pick(withMeshes, rng);
    const fs::path mesh = pick(base.meshes, rng);
    m.scenario = base.main;
    m.target = fs::relative(mesh, m_root).string();
    const std::string bytes = mutateOneMesh(rng, mesh, mesh, m.description);
    write(mesh, bytes);
    m_touched.push_back(mesh);
    return m;
  }
  const BaseScenario& base = pick(m_bases, rng);
  const fs::path file = pick(base.files, rng);
  m.scenario = base.main;
  m.target = fs::relative(file, m_root).string();
  std::string text = m_originals.at(file);
  const int count = std::uniform_int_distribution<int>(0, 3)(rng) == 0 ? 2 + std::uniform_int_distribution<int>(0, 1)(rng) : 1;
  for (int k = 0; k < count; ++k) {
    std::string what;
    text = mutateYaml(text, rng, m_meshTargets, what);
    m.description += (k == 0 ? "" : "; ") + what;
  }
  m.description = m.target + ": " + m.description;
  write(file, text);
  m_touched.push_back(file);
  // A mutated mesh where the text names one.
  const fs::path scenarios = m_root / "scenarios";
  for (const auto& [name, source] : {std::pair<const char*, const char*>{"fuzzed.stl", "meshes/charpy_blade.stl"},
                                     std::pair<const char*, const char*>{"fuzzed.obj", "meshes/example_blade_inch.obj"}}) {
    if (text.find(name) == std::string::npos) continue;
    std::string what;
    const std::string bytes = mutateOneMesh(rng, m_root / source, scenarios / name, what);
    write(scenarios / name, bytes);
    m_touched.push_back(scenarios / name);
    m.description += "; " + what;
  }
  return m;
}

void FuzzWorkspace::restore() {
  for (const fs::path& file : m_touched) {
    const auto original = m_originals.find(file);
    if (original != m_originals.end()) write(file, original->second);
    else fs::remove(file);
  }
  m_touched.clear();
}

Verdict runMutant(const Mutant& mutant, const fs::path& scratchRoot, const MutantRunOptions& options) {
  app::ScenarioDef def;
  try {
    def = app::loadScenario(mutant.scenario.string());
  } catch (const app::ScenarioError& e) {
    return refusedWith(e.problems(), "load", scratchRoot, mutant.scenario);
  } catch (const std::exception& e) {
    return internalError("load", e.what());
  }
  std::string checkOutput;
  try {
    checkOutput = app::checkScenario(def);
  } catch (const app::ScenarioError& e) {
    return refusedWith(e.problems(), "check", scratchRoot, mutant.scenario);
  } catch (const std::exception& e) {
    return internalError("check", e.what());
  }
  app::RunOptions run;
  run.outputDir = options.outputDir.string();
  run.overwrite = true;
  run.maxSteps = options.steps;
  run.threads = options.threads;
  run.quiet = true;
  std::ostringstream log;
  run.log = &log;
  std::string nonFinite;
  run.afterStep = [&nonFinite](coupling::Simulation& sim) {
    if (nonFinite.empty()) nonFinite = firstNonFinite(sim);
  };
  app::RunReport report;
  try {
    report = app::runScenario(def, run);
  } catch (const app::ScenarioError& e) {
    Verdict v = refusedWith(e.problems(), "run", scratchRoot, mutant.scenario);
    v.outcome = Outcome::Bad;
    v.why = "`agridem run` refused what `agridem check` accepted";
    return v;
  } catch (const std::exception& e) {
    return internalError("run", e.what());
  }
  Verdict v;
  v.stage = "run";
  v.checkOutput = checkOutput;
  v.messages = {report.message};
  if (report.exitCode == app::kExitOk) {
    if (!nonFinite.empty()) v.why = "the run completed with a non-finite state (" + nonFinite + ")";
    else if (report.steps > options.steps) v.why = "the run took " + std::to_string(report.steps) + " steps";
    else v.outcome = Outcome::Ran;
  } else if (report.exitCode == app::kExitNumerical) {
    v.why = unlocatedRunFailure(report.message);
    if (v.why.empty()) v.outcome = Outcome::RunFailed;
  } else {
    v.why = "the run ended with exit code " + std::to_string(report.exitCode) + ": " + report.message;
  }
  return v;
}

}  // namespace agridem_fuzz
