// The scenario loader: a valid file gives the right SI values; every kind of bad input gives
// its exact message (file, line, key path, value, rule), all problems at once.
#include "apps/scenario_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace app {
namespace {

const std::string kScenarioDir = std::string(AGRIDEM_SOURCE_DIR) + "/scenarios";

// A valid scenario; the tests below break one thing at a time.
static constexpr char kValid[] = R"(
name: unit_test
materials:
  grain: {density: 1.2 g/cm^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
contact:
  particle_particle: {restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
  bark: {type: two_sphere, radius: 2.57623 mm, material: grain}
specimen:
  type: lattice
  template: ball
  origin: [0, 0, 10 mm]
  count: [2, 3, 4]
  spacing: 6 mm
parts:
  tray: {mesh: meshes/tray.stl, unit: mm, material: steel}
  tool:
    mesh: meshes/tray.stl
    unit: mm
    motion: kinematic
    velocity: [0, 0, -200 mm/min]
    position: [0, 0, 50 mm]
    orientation: {axis: [0, 0, 1], angle: 90 deg}
solver:
  time_step: 2 us
  stop: {part: tool, displacement: 50 mm}
  loading_speedup: 100
output:
  interval: 10 ms
test: {kind: bending, part: tool, direction: [0, 0, -1], real_speed: 200 mm/min}
)";

// The problems of loading `text` as "test.yaml", or an empty list if it loads.
std::vector<std::string> problemsOf(const std::string& text) {
  try {
    loadScenarioText(text, "test.yaml", kScenarioDir);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

// kValid with `from` replaced by `to` (which must occur exactly once).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(s.find(from, at + 1), std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(ScenarioYaml, ValidFileInSi) {
  const ScenarioDef def = loadScenarioText(kValid, "test.yaml", kScenarioDir);
  EXPECT_EQ(def.name, "unit_test");
  ASSERT_EQ(def.materials.size(), 2u);
  EXPECT_DOUBLE_EQ(def.materials[0].density, 1200.0);
  EXPECT_DOUBLE_EQ(def.materials[0].youngsModulus, 2.0 * 10e6 * 1.25);  // E = 2 G (1 + nu)
  EXPECT_DOUBLE_EQ(def.materials[1].youngsModulus, 210e9);
  ASSERT_EQ(def.templates.size(), 2u);
  ASSERT_EQ(def.templates[1].spheres.size(), 2u);  // two_sphere: spacing defaults to r
  EXPECT_NEAR((def.templates[1].spheres[1].first - def.templates[1].spheres[0].first).norm(), 2.57623e-3, 1e-15);
  EXPECT_EQ(def.specimen.kind, SpecimenKind::Lattice);
  EXPECT_EQ(def.specimen.count, (std::array<int, 3>{2, 3, 4}));
  EXPECT_DOUBLE_EQ(def.specimen.origin.z(), 0.01);
  ASSERT_EQ(def.parts.size(), 2u);
  EXPECT_DOUBLE_EQ(def.parts[0].unitToMetre, 1e-3);
  EXPECT_EQ(def.parts[1].motion, PartMotion::Kinematic);
  EXPECT_NEAR(def.parts[1].velocity.z(), -0.2 / 60.0, 1e-17);
  EXPECT_NEAR((def.parts[1].orientation * dem::Vec3::UnitX() - dem::Vec3::UnitY()).norm(), 0.0, 1e-15);
  ASSERT_TRUE(def.solver.timeStep.has_value());
  EXPECT_DOUBLE_EQ(*def.solver.timeStep, 2e-6);
  EXPECT_EQ(def.solver.stopPart, "tool");
  EXPECT_DOUBLE_EQ(def.solver.stopDisplacement, 0.05);
  EXPECT_DOUBLE_EQ(def.solver.loadingSpeedup, 100.0);
  EXPECT_DOUBLE_EQ(def.output.interval, 0.01);
  EXPECT_DOUBLE_EQ(def.output.seriesInterval, 0.001);  // default: interval / 10
  EXPECT_EQ(def.test.kind, TestKind::Bending);
  EXPECT_NEAR(def.test.realSpeed, 0.2 / 60.0, 1e-17);
  // Defaults.
  EXPECT_DOUBLE_EQ(def.geometryContact.restitution, 0.5);
  EXPECT_TRUE(def.solver.attractiveNormalForce);
  ASSERT_EQ(def.sources.size(), 1u);
  EXPECT_EQ(def.sources[0].second, kValid);
}

TEST(ScenarioYaml, OutOfRange) {
  EXPECT_EQ(problemsOf(edited("poisson: 0.25", "poisson: 0.7")),
            std::vector<std::string>{"test.yaml:4: materials.grain.poisson = 0.7: must be in (-1, 0.5)"});
  EXPECT_EQ(problemsOf(edited("restitution: 0.5", "restitution: 1.5")),
            std::vector<std::string>{"test.yaml:7: contact.particle_particle.restitution = 1.5: must be in (0, 1]"});
  EXPECT_EQ(problemsOf(edited("time_step: 2 us", "time_step: -1 us")),
            std::vector<std::string>{"test.yaml:27: solver.time_step = -1 us: must be > 0"});
  EXPECT_EQ(problemsOf(edited("count: [2, 3, 4]", "count: [2, 0, 4]")),
            std::vector<std::string>{"test.yaml:15: specimen.count[1] = 0: must be in [1, 1000]"});
}

TEST(ScenarioYaml, WrongDimension) {
  EXPECT_EQ(problemsOf(edited("radius: 2.5 mm", "radius: 2.5 kg")),
            std::vector<std::string>{
                "test.yaml:9: templates.ball.radius = 2.5 kg: wrong dimension: expected length (m, mm), got mass (kg, g)"});
  EXPECT_EQ(problemsOf(edited("velocity: [0, 0, -200 mm/min]", "velocity: [0, 0, -200 mm]")),
            std::vector<std::string>{"test.yaml:23: parts.tool.velocity[2] = -200 mm: wrong dimension: expected speed "
                                     "(m/s, mm/min), got length (m, mm)"});
  EXPECT_EQ(problemsOf(edited("unit: mm, material", "unit: kg, material")),
            std::vector<std::string>{
                "test.yaml:18: parts.tray.unit = kg: wrong dimension: expected length (m, mm), got mass (kg, g)"});
}

TEST(ScenarioYaml, UnknownKeyWithNearestKnownKey) {
  EXPECT_EQ(problemsOf(edited("poisson: 0.3}", "poison: 0.3}")),
            std::vector<std::string>{"test.yaml:5: materials.steel.poison: unknown key (did you mean \"poisson\"?)"});
  EXPECT_EQ(problemsOf(edited("loading_speedup: 100", "loading_speedup: 100\n  threads: 4")),
            std::vector<std::string>{"test.yaml:30: solver.threads: unknown key (known keys: time_step, auto_fraction, "
                                     "duration, stop, gravity, skin, expected_impact_speed, loading_speedup, large_overlap, "
                                     "wall_damping_mass, min_clearance, max_removed_fraction, domain)"});
}

TEST(ScenarioYaml, WrongType) {
  EXPECT_EQ(problemsOf(edited("interval: 10 ms", "interval: [10 ms]\n  particles: maybe")),
            (std::vector<std::string>{
                "test.yaml:31: output.interval = [10 ms]: must be a value with a unit of time (s, ms, min)",
                "test.yaml:32: output.particles = maybe: must be true or false"}));
  EXPECT_EQ(problemsOf(edited("origin: [0, 0, 10 mm]", "origin: 10 mm")),
            std::vector<std::string>{
                "test.yaml:14: specimen.origin = 10 mm: must be a list of 3 values of length (m, mm), e.g. [0, 0, 10 mm]"});
  EXPECT_EQ(problemsOf(edited("kind: bending", "kind: bend")),
            std::vector<std::string>{"test.yaml:32: test.kind = bend: must be one of: none, bending, compression, cutting"});
}

TEST(ScenarioYaml, MissingRequiredKey) {
  EXPECT_EQ(problemsOf(edited("    velocity: [0, 0, -200 mm/min]\n", "")),
            std::vector<std::string>{"test.yaml:20: parts.tool.velocity: missing required key"});
  EXPECT_EQ(problemsOf(edited("  stop: {part: tool, displacement: 50 mm}\n", "")),
            std::vector<std::string>{"test.yaml:27: solver.duration: missing required key (or solver.stop)"});
}

TEST(ScenarioYaml, UnknownNames) {
  EXPECT_EQ(problemsOf(edited("material: grain}\n  bark", "material: grian}\n  bark")),
            std::vector<std::string>{"test.yaml:9: templates.ball.material = grian: no material of that name (known: grain, steel)"});
  EXPECT_EQ(problemsOf(edited("part: tool, displacement", "part: tray, displacement")),
            std::vector<std::string>{"test.yaml:28: solver.stop.part = tray: must name a kinematic part"});
}

TEST(ScenarioYaml, MeshProblems) {
  EXPECT_EQ(problemsOf(edited("tray: {mesh: meshes/tray.stl", "tray: {mesh: meshes/missing.stl")),
            std::vector<std::string>{"test.yaml:18: parts.tray.mesh = meshes/missing.stl: cannot read " + kScenarioDir +
                                     "/meshes/missing.stl: No such file or directory"});
  // A unit forgotten: the millimetre mesh read as metres is 1000 times too large.
  EXPECT_EQ(problemsOf(edited("unit: mm, material", "unit: m, material")),
            std::vector<std::string>{"test.yaml:18: parts.tray.mesh = meshes/tray.stl: mesh is 120 m across against a "
                                     "specimen of 0.0274499 m: must be within 1/100 to 100 times the specimen size (check "
                                     "parts.tray.unit)"});
}

TEST(ScenarioYaml, UnreadableMesh) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "agridem_unreadable_mesh";
  std::filesystem::create_directories(dir / "meshes");
  std::filesystem::copy_file(kScenarioDir + "/meshes/tray.stl", dir / "meshes/tray.stl",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "meshes/garbage.stl") << "this is not a mesh\n";
  const std::string text = edited("tray: {mesh: meshes/tray.stl", "tray: {mesh: meshes/garbage.stl");
  std::vector<std::string> problems;
  try {
    loadScenarioText(text, "test.yaml", dir.string());
  } catch (const ScenarioError& e) {
    problems = e.problems();
  }
  const std::string file = (dir / "meshes/garbage.stl").string();
  EXPECT_EQ(problems, std::vector<std::string>{"test.yaml:18: parts.tray.mesh = meshes/garbage.stl: cannot be used: " +
                                               file + ": cannot be read as a mesh (assimp: Failed to determine STL "
                                               "storage representation for " + file +
                                               ".): the file must be a mesh format assimp reads (STL, OBJ, PLY, glTF, ...)"});
}

TEST(ScenarioYaml, AllProblemsAtOnceInFileOrder) {
  std::string text = edited("poisson: 0.25", "poisson: 0.7");
  text.replace(text.find("radius: 2.5 mm"), 14, "radius: 2.5 kg");
  text.replace(text.find("interval: 10 ms"), 15, "intervall: 10 ms");
  EXPECT_EQ(problemsOf(text),
            (std::vector<std::string>{
                "test.yaml:4: materials.grain.poisson = 0.7: must be in (-1, 0.5)",
                "test.yaml:9: templates.ball.radius = 2.5 kg: wrong dimension: expected length (m, mm), got mass (kg, g)",
                "test.yaml:31: output.intervall: unknown key (did you mean \"interval\"?)"}));
}

TEST(ScenarioYaml, SyntaxError) {
  EXPECT_EQ(problemsOf("materials: {grain: [1, 2\n"),
            std::vector<std::string>{"test.yaml:2: YAML syntax error: end of sequence flow not found"});
}

TEST(ScenarioYaml, IncludesMergeAndNameTheRightFile) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "agridem_include_test";
  std::filesystem::create_directories(dir / "meshes");
  std::filesystem::copy_file(kScenarioDir + "/meshes/tray.stl", dir / "meshes/tray.stl",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream base(dir / "base.yaml");
    base << "materials:\n  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}\n"
            "  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.9}\n"
            "templates:\n  ball: {type: sphere, radius: 2.5 mm, material: grain}\n";
    std::ofstream main(dir / "main.yaml");
    main << "include: base.yaml\n"
            "materials:\n  grain: {density: 1000 kg/m^3}\n"
            "specimen: {type: particles, particles: [{template: ball, position: [0, 0, 0.01]}]}\n"
            "parts:\n  tray: {mesh: meshes/tray.stl, unit: mm, material: steel}\n"
            "solver: {time_step: auto, duration: 1 ms}\n";
  }
  const std::string mainFile = (dir / "main.yaml").string();
  try {
    loadScenario(mainFile);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    // The bad Poisson ratio is in the included file, and the message says so.
    EXPECT_EQ(e.problems(), std::vector<std::string>{(dir / "base.yaml").string() +
                                                     ":3: materials.steel.poisson = 0.9: must be in (-1, 0.5)"});
  }
  {
    std::ofstream base(dir / "base.yaml");
    base << "materials:\n  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}\n"
            "  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}\n"
            "templates:\n  ball: {type: sphere, radius: 2.5 mm, material: grain}\n";
  }
  const ScenarioDef def = loadScenario(mainFile);
  ASSERT_EQ(def.materials.size(), 2u);
  EXPECT_DOUBLE_EQ(def.materials[0].density, 1000.0);                    // overridden by main.yaml
  EXPECT_DOUBLE_EQ(def.materials[0].youngsModulus, 2.0 * 10e6 * 1.25);   // kept from base.yaml
  EXPECT_EQ(def.sources.size(), 2u);
  EXPECT_EQ(def.name, "main");
}

TEST(ScenarioYaml, IncludeProblems) {
  EXPECT_EQ(problemsOf(std::string("include: nowhere.yaml\n") + kValid),
            std::vector<std::string>{"test.yaml:1: include = nowhere.yaml: cannot read " + kScenarioDir +
                                     "/nowhere.yaml: No such file or directory"});
}

TEST(ScenarioYaml, IncludeCycle) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "agridem_include_cycle";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.yaml") << "include: b.yaml\n";
  std::ofstream(dir / "b.yaml") << "include: a.yaml\n";
  try {
    loadScenario((dir / "a.yaml").string());
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.problems(), std::vector<std::string>{(dir / "b.yaml").string() +
                                                     ":1: include = a.yaml: include cycle (the file includes itself)"});
  }
}

TEST(ScenarioYaml, UnknownUnitAndBadChoice) {
  EXPECT_EQ(problemsOf(edited("spacing: 6 mm", "spacing: 6 mmm")),
            std::vector<std::string>{"test.yaml:16: specimen.spacing = 6 mmm: unknown unit \"mmm\""});
  EXPECT_EQ(problemsOf(edited("loading_speedup: 100", "loading_speedup: 100\n  large_overlap: ignore")),
            std::vector<std::string>{"test.yaml:30: solver.large_overlap = ignore: must be one of: stop, warn"});
  EXPECT_EQ(problemsOf(edited("loading_speedup: 100", "loading_speedup: 100\n  wall_damping_mass: heavy")),
            std::vector<std::string>{
                "test.yaml:30: solver.wall_damping_mass = heavy: must be one of: body, infinite"});
}

// solver.wall_damping_mass: "body" by default (the part's effective mass in the contact's
// damping), "infinite" for EDEM's reading (coupling::WallDampingMass).
TEST(ScenarioYaml, WallDampingMassKey) {
  EXPECT_TRUE(loadScenarioText(kValid, "test.yaml", kScenarioDir).solver.wallDampingBodyMass);
  EXPECT_TRUE(loadScenarioText(edited("loading_speedup: 100", "loading_speedup: 100\n  wall_damping_mass: body"),
                               "test.yaml", kScenarioDir)
                  .solver.wallDampingBodyMass);
  EXPECT_FALSE(loadScenarioText(edited("loading_speedup: 100", "loading_speedup: 100\n  wall_damping_mass: infinite"),
                                "test.yaml", kScenarioDir)
                   .solver.wallDampingBodyMass);
}

TEST(ScenarioYaml, EditDistance) {
  EXPECT_EQ(editDistance("poison", "poisson"), 1);
  EXPECT_EQ(editDistance("", "abc"), 3);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3);
}

}  // namespace
}  // namespace app
