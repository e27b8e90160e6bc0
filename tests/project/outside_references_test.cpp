// No file of the project refers to a file outside the repository: no folder beside it (the
// shared folder of the machine it was developed on), no machine path, no section of an outside
// document (a "section 0" that no document of the project has), no document name the project
// does not have, and no relative path in a document or scenario that leads out of the tree.
// The patterns are spelt in pieces here so that this file does not match them itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
const fs::path kSource = fs::weakly_canonical(AGRIDEM_SOURCE_DIR);

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Finding {
  size_t line = 0;
  std::string what;
};

bool isNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '/' || c == '-';
}

size_t lineOf(const std::string& text, size_t at) {
  return 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// The path-like word around position `at`: letters, digits and _ . / - on both sides.
std::string wordAround(const std::string& text, size_t at, size_t* start = nullptr) {
  size_t from = at, to = at;
  while (from > 0 && isNameChar(text[from - 1])) --from;
  while (to < text.size() && isNameChar(text[to])) ++to;
  if (start) *start = from;
  return text.substr(from, to - from);
}

bool isInside(const fs::path& p) {
  const fs::path rel = p.lexically_normal().lexically_relative(kSource);
  return !rel.empty() && *rel.begin() != "..";
}

// The findings in `text`, the contents of `file` (a path inside the source tree: relative
// paths are resolved from its folder). `names` holds the file names of the project.
std::vector<Finding> scanText(const std::string& text, const fs::path& file, const std::set<std::string>& names) {
  std::vector<Finding> out;
  auto add = [&](size_t at, const std::string& what) { out.push_back({lineOf(text, at), what}); };
  // 1. The folder beside the repository and its parts.
  const std::string outside[] = {std::string("../") + "shared", std::string("shared/") + "peers",
                                 std::string("shared/") + "docs", std::string("shared/") + "seed",
                                 std::string("shared/") + "hooks"};
  for (const std::string& s : outside)
    for (size_t at = text.find(s); at != std::string::npos; at = text.find(s, at + 1))
      add(at, "names '" + wordAround(text, at) + "', a folder outside the repository");
  // 2. Machine paths (a path that starts at one of these folders, not a relative path that
  //    happens to contain the name).
  for (const char* root : {"work", "home", "root", "tmp", "Users", "mnt", "scratch", "shared"}) {
    const std::string s = std::string("/") + root + "/";
    for (size_t at = text.find(s); at != std::string::npos; at = text.find(s, at + 1))
      if (at == 0 || !isNameChar(text[at - 1]) || text[at - 1] == '/')
        add(at, "names the machine path '" + wordAround(text, at) + "'");
  }
  // 3. Section 0 of a document: no document of the project numbers one.
  const std::string section0 = std::string("\xC2\xA7") + "0";
  for (size_t at = text.find(section0); at != std::string::npos; at = text.find(section0, at + 1))
    if (at + section0.size() >= text.size() || !std::isdigit(static_cast<unsigned char>(text[at + section0.size()])))
      add(at, "cites a section 0, which no document of the project has (an outside document's numbering)");
  // 4. Every document named exists in the project.
  for (size_t at = text.find(".md"); at != std::string::npos; at = text.find(".md", at + 1)) {
    const size_t end = at + 3;
    if (end < text.size() && std::isalnum(static_cast<unsigned char>(text[end]))) continue;  // .mdx
    size_t from = 0;
    std::string word = wordAround(text, at, &from);
    word = word.substr(0, end - from);
    if (from > 0 && text[from - 1] == '\\' && !word.empty()) word.erase(0, 1);  // "\nmodel.md" in a literal
    while (!word.empty() && word.front() == '/') word.erase(0, 1);
    const std::string stem = word.substr(0, word.size() - 3);
    if (stem.empty() || stem.back() == '/' || stem.back() == '.') continue;
    const fs::path named(word);
    const bool found = fs::exists(kSource / named) || fs::exists(file.parent_path() / named) ||
                       names.count(named.filename().string()) > 0;
    if (!found) add(at, "names the document '" + word + "', which the project does not have");
  }
  // 5. Relative paths of documents and scenario files lead to files of the tree (a script's
  //    paths are relative to where it runs, and are not checked here).
  const std::string ext = file.extension().string();
  if (ext == ".md" || ext == ".yaml") {
    for (size_t at = text.find("../"); at != std::string::npos; at = text.find("../", at + 1)) {
      size_t from = 0;
      const std::string word = wordAround(text, at, &from);
      if (from != at) continue;  // the second "../" of "../../x", or "a/../b"
      if (!isInside(file.parent_path() / word))
        add(at, "the relative path '" + word + "' leads out of the repository");
    }
  }
  return out;
}

// The project's text files: sources, scripts, documents, scenarios, build files.
std::vector<fs::path> projectFiles() {
  const std::set<std::string> extensions = {".md", ".cpp", ".h", ".yaml", ".yml", ".py", ".sh", ".txt", ".cmake", ".in"};
  std::vector<fs::path> out;
  for (const char* top : {"apps", "bench", "cmake", "coupling", "dem", "docs", "machine", "meshes", "python",
                          "scenarios", "studies", "tests", "tools", ".ci"}) {
    if (!fs::exists(kSource / top)) continue;
    for (auto it = fs::recursive_directory_iterator(kSource / top); it != fs::recursive_directory_iterator(); ++it) {
      if (it->is_directory() && it->path().filename() == "__pycache__") {
        it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file()) continue;
      const std::string ext = it->path().extension().string();
      if (extensions.count(ext) > 0 || (ext.empty() && std::string(top) == ".ci")) out.push_back(it->path());
    }
  }
  for (const char* root : {"README.md", "CMakeLists.txt"})
    if (fs::exists(kSource / root)) out.push_back(kSource / root);
  return out;
}

std::set<std::string> fileNames() {
  std::set<std::string> out;
  for (const fs::path& p : projectFiles()) out.insert(p.filename().string());
  return out;
}

TEST(OutsideReferences, NoProjectFileRefersOutsideTheRepository) {
  const std::vector<fs::path> files = projectFiles();
  // The project has some three hundred such files; far fewer means the scan broke.
  ASSERT_GE(files.size(), 150u);
  const std::set<std::string> names = fileNames();
  for (const fs::path& f : files)
    for (const Finding& x : scanText(readText(f), f, names))
      ADD_FAILURE() << fs::relative(f, kSource).string() << ":" << x.line << ": " << x.what;
}

// The scan itself finds each kind of reference, and only those.
TEST(OutsideReferences, ScanFindsEachKind) {
  const std::set<std::string> names = fileNames();
  // A document and a scenario of the project as the files the texts stand in (only their folder
  // and extension matter).
  const std::string bad = std::string("PEERS_DIR=$REPO/../") + "shared/" + "peers\n" +    // 1 (twice: both patterns)
                          "see /" + "work/main/docs\n" +                                // 2
                          "(verification.md \xC2\xA7" + "0.4)\n" +                    // 3
                          "the rule of nosuch_style" + ".md\n" +                        // 4
                          "mesh: ../../" + "outside.stl\n" +                            // 5
                          "-o /" + "tmp/x and cd /" + "home/user\n";                    // 2 (twice)
  std::vector<size_t> lines;
  for (const Finding& x : scanText(bad, kSource / "docs" / "output.md", names)) lines.push_back(x.line);
  std::sort(lines.begin(), lines.end());
  EXPECT_EQ(lines, (std::vector<size_t>{1, 1, 2, 3, 4, 5, 6, 6}));

  const std::string good = std::string("mesh: ../meshes/press_jaw.stl (docs/model.md ") + "\xC2\xA7" + "4, model.md " +
                           "\xC2\xA7" + "10; meshes/README.md)\n" + "mktemp -d \"${TMPDIR:-/tmp}/x.XXXXXX\"\n" +
                           "results/tmp/ and build/home/x and /usr/bin/python3\n" +
                           "\"see model.md \\nmodel.md\" and docs/*.md\n";
  for (const Finding& x : scanText(good, kSource / "scenarios" / "demo_settle.yaml", names))
    ADD_FAILURE() << "line " << x.line << ": " << x.what;
}

}  // namespace
