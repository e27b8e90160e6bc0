// Every citation of docs/model.md in the project ("model.md §5", "docs/model.md §1-3, §5",
// "model.md section 8", "model.md §7.4") names a section that docs/model.md has.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
const fs::path kSource = AGRIDEM_SOURCE_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Section numbers of docs/model.md: "## 5. Bonds" gives "5", "### 5.3 The beam" gives "5.3".
std::set<std::string> modelSections() {
  std::set<std::string> out;
  std::istringstream lines(readText(kSource / "docs/model.md"));
  const std::regex heading(R"(^#{2,3} (\d+(?:\.\d+)?)\.? )");
  std::string line;
  std::smatch m;
  while (std::getline(lines, line))
    if (std::regex_search(line, m, heading)) out.insert(m[1].str());
  return out;
}

struct Citation {
  std::string where;    // file:line
  std::string section;  // "5" or "7.4"
};

// The citations in one file: after each "model.md", the section tokens up to the end of the
// clause (a ')', ';', ':', a newline, or the name of another document).
void collect(const fs::path& file, std::vector<Citation>& out) {
  const std::string text = readText(file);
  const std::regex token(R"((?:§|section )(\d+)(?:\.(\d+))?(?:-(\d+))?)");
  for (size_t at = text.find("model.md"); at != std::string::npos; at = text.find("model.md", at + 1)) {
    const size_t from = at + 8;
    size_t to = text.find_first_of(");:\n", from);
    to = std::min({to, text.find(".md", from), from + 40, text.size()});
    const std::string clause = text.substr(from, to - from);
    const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    const std::string where = fs::relative(file, kSource).string() + ":" + std::to_string(line);
    for (std::sregex_iterator it(clause.begin(), clause.end(), token), end; it != end; ++it) {
      const std::smatch& m = *it;
      if (m[2].matched) {
        out.push_back({where, m[1].str() + "." + m[2].str()});
        continue;
      }
      const int first = std::stoi(m[1].str());
      const int last = m[3].matched ? std::stoi(m[3].str()) : first;
      for (int n = first; n <= last; ++n) out.push_back({where, std::to_string(n)});
    }
  }
}

TEST(ModelCitations, EverySectionCitedExists) {
  const std::set<std::string> sections = modelSections();
  ASSERT_GE(sections.size(), 10u) << "docs/model.md has too few numbered sections";
  std::vector<Citation> citations;
  const std::set<std::string> extensions = {".md", ".cpp", ".h", ".yaml", ".py", ".sh", ".txt", ".cmake"};
  for (const char* top : {"apps", "bench", "coupling", "dem", "docs", "machine", "meshes", "scenarios", "tests", "tools"}) {
    if (!fs::exists(kSource / top)) continue;
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(kSource / top))
      if (e.is_regular_file() && extensions.count(e.path().extension().string()) > 0) collect(e.path(), citations);
  }
  collect(kSource / "README.md", citations);
  // The project cites model.md by section in some forty places; far fewer means the scan broke.
  EXPECT_GE(citations.size(), 40u);
  for (const Citation& c : citations)
    EXPECT_TRUE(sections.count(c.section) > 0) << c.where << ": cites model.md §" << c.section
                                               << ", which docs/model.md does not have";
}

// The scan itself: a clause stops at the next document's name, ranges expand.
TEST(ModelCitations, ScanReadsRangesAndStopsAtOtherDocuments) {
  const fs::path p = fs::path(testing::TempDir()) / ("model_citations_" + std::to_string(::getpid()) + ".md");
  std::ofstream(p) << "see model.md §1-3, §5 and (model.md section 8)\nmodel.md §4 / energy.md §6.1\n";
  std::vector<Citation> c;
  collect(p, c);
  fs::remove(p);
  std::vector<std::string> got;
  for (const Citation& x : c) got.push_back(x.section);
  EXPECT_EQ(got, (std::vector<std::string>{"1", "2", "3", "5", "8", "4"}));
}

}  // namespace
