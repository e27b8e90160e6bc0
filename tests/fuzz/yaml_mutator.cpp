// Mutations of scenario text, on its lines and on the keys and values found in them (a small
// scanner of block and flow YAML, good enough to find where keys and values are written).
#include "tests/fuzz/yaml_mutator.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <string_view>

namespace agridem_fuzz {
namespace {

// A key or a value in the text: line (0-based) and the byte range in that line.
struct Span {
  std::size_t line = 0;
  std::size_t begin = 0;
  std::size_t end = 0;
};

struct Scanned {
  std::vector<Span> keys;
  std::vector<Span> values;
};

bool isKeyChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

// Finds keys (`name:`) and plain values in `line`; `depth` is the flow depth ({ and [) carried
// from line to line, so that a flow map spread over two lines is read as one.
void scanLine(const std::string& s, std::size_t lineIndex, int& depth, Scanned& out) {
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    if (i >= s.size() || s[i] == '#') return;
    const char c = s[i];
    if (c == '-' && depth == 0 && (i + 1 == s.size() || s[i + 1] == ' ')) {
      ++i;
      continue;
    }
    if (c == '{' || c == '[') {
      ++depth;
      ++i;
      continue;
    }
    if (c == '}' || c == ']') {
      if (depth > 0) --depth;
      ++i;
      continue;
    }
    if (c == ',') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && isKeyChar(s[j])) ++j;
    if (j > i && j < s.size() && s[j] == ':' && (j + 1 == s.size() || s[j + 1] == ' ')) {
      out.keys.push_back({lineIndex, i, j});
      i = j + 1;
      continue;
    }
    std::size_t end = i;
    if (c == '"' || c == '\'') {
      end = s.find(c, i + 1);
      end = end == std::string::npos ? s.size() : end + 1;
    } else {
      while (end < s.size()) {
        const char d = s[end];
        if (depth > 0 && (d == ',' || d == ']' || d == '}')) break;
        if (d == '#' && end > 0 && s[end - 1] == ' ') break;
        ++end;
      }
    }
    std::size_t trimmed = end;
    while (trimmed > i && s[trimmed - 1] == ' ') --trimmed;
    if (trimmed > i) out.values.push_back({lineIndex, i, trimmed});
    if (end == i) ++end;  // nothing read: step over the character
    i = end;
  }
}

Scanned scan(const std::vector<std::string>& lines) {
  Scanned out;
  int depth = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) scanLine(lines[l], l, depth, out);
  return out;
}

std::string joinLines(const std::vector<std::string>& lines, bool finalNewline) {
  std::string text;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    text += lines[l];
    if (l + 1 < lines.size() || finalNewline) text += '\n';
  }
  return text;
}

template <typename T>
const T& pick(const std::vector<T>& items, std::mt19937_64& rng) {
  return items[std::uniform_int_distribution<std::size_t>(0, items.size() - 1)(rng)];
}

std::size_t below(std::size_t n, std::mt19937_64& rng) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); }

// Lines that hold something (not blank, not only a comment): deleting a comment tests nothing.
std::vector<std::size_t> contentLines(const std::vector<std::string>& lines) {
  std::vector<std::size_t> out;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const std::size_t first = lines[l].find_first_not_of(' ');
    if (first != std::string::npos && lines[l][first] != '#') out.push_back(l);
  }
  return out;
}

// The number at the start of a value ("2.5" of "2.5 mm"), its length; 0 when there is none.
std::size_t numberLength(std::string_view v) {
  std::size_t n = 0;
  while (n < v.size() && (std::isdigit(static_cast<unsigned char>(v[n])) != 0 || v[n] == '.' || v[n] == '-' ||
                          v[n] == '+' || v[n] == 'e' || v[n] == 'E'))
    ++n;
  bool digit = false;
  for (std::size_t k = 0; k < n; ++k) digit = digit || std::isdigit(static_cast<unsigned char>(v[k])) != 0;
  return digit ? n : 0;
}

const std::vector<std::string> kOtherTypes = {"\"a text\"", "[1, 2]", "{a: 1}", "", "~", "[]", "{}", "true",
                                              "[[1, 2], 3]", "{x: {y: [~]}}", "''", "-", "&anchor 1", "*nowhere",
                                              "!!binary aGVsbG8=", "? complex", "|\n  block text", "null"};
const std::vector<std::string> kExtremeNumbers = {"0",     "-1",    "1e308",  "-1e308", "nan",  "inf",   "-inf",
                                                  "1e-300", "-1e-300", "99999999999999999999", "-9223372036854775809",
                                                  "4294967296", "2147483648", "1e309", "0x10", "-0", "5e-324",
                                                  "1.7976931348623157e308", ".nan", "1000000"};
const std::vector<std::string> kUnits = {"kg",  "m/s",   "mm",    "s",     "MPa",  "deg",   "kg/m^3", "N",  "furlong",
                                         "m^-99", "%",   "rpm",   "J",     "m^2",  "1/s",   "mm/min", "g",  "kg m^2",
                                         "in",  "m^999999999", "s^-2", "rad/s", "GPa m", "// /", "J^1500000000",
                                         "m^2147483647 m", "m/m^-2147483648", "m^99 m^99 m^99 m^99", "m^+3", "m^"};
// Bytes that readers trip on: control characters, NUL, a BOM, valid and broken UTF-8.
const std::vector<std::string> kInsertions = {std::string(1, '\0'), "\t", "\r", "\xef\xbb\xbf", "\xc3\xa9", "\xc2\xb5",
                                              "\xe2\x86\x92", "\xf0\x9f\x98\x80", "\xc3\x28", "\xff\xfe", "\x80",
                                              "\xed\xa0\x80", "\n", ": ", "- ", "{", "]", "'", "\"", "&a ", "*a",
                                              "%YAML 1.2\n", "---\n", "? ", "!tag ", "\\", "\x1b[0m", "\x7f",
                                              // Deep nesting (a reader that recurses without a bound
                                              // overflows its stack) and a very long line.
                                              std::string(5000, '['), std::string(3000, '{') + "a: 1",
                                              std::string(100000, 'x')};

std::string show(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      static const char* const kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

std::string lineTag(std::size_t line) { return "line " + std::to_string(line + 1); }

enum class Kind {
  DeleteLine, DuplicateLine, SwapLines, Reindent, OtherType, Extreme, WrongUnit, BareNumber, Truncate,
  InsertBytes, RenameKey, MeshPath
};

// Relative weights of the kinds, in the order above.
constexpr std::array<double, 12> kWeights = {10, 8, 6, 8, 12, 16, 10, 6, 5, 8, 10, 8};

std::string typo(const std::string& key, std::mt19937_64& rng) {
  std::string k = key;
  switch (below(6, rng)) {
    case 0:
      if (k.size() > 1) k.erase(below(k.size(), rng), 1);
      break;
    case 1:
      if (k.size() > 1) {
        const std::size_t p = below(k.size() - 1, rng);
        std::swap(k[p], k[p + 1]);
      }
      break;
    case 2: k.insert(below(k.size() + 1, rng), 1, static_cast<char>('a' + below(26, rng))); break;
    case 3: k[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(k[0]))); break;
    case 4: k += "s"; break;
    default: k = k + "_" + k; break;
  }
  return k == key ? key + "x" : k;
}

}  // namespace

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      if (start < text.size()) lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return lines;
}

std::string mutateYaml(const std::string& text, std::mt19937_64& rng, const MeshPathTargets& meshTargets,
                       std::string& description) {
  std::vector<std::string> lines = splitLines(text);
  const bool finalNewline = !text.empty() && text.back() == '\n';
  const std::vector<std::size_t> content = contentLines(lines);
  const Scanned found = scan(lines);
  std::vector<Span> numeric, meshValues;
  for (const Span& v : found.values) {
    const std::string_view value = std::string_view(lines[v.line]).substr(v.begin, v.end - v.begin);
    if (numberLength(value) > 0) numeric.push_back(v);
  }
  for (const Span& k : found.keys) {
    if (lines[k.line].compare(k.begin, k.end - k.begin, "mesh") != 0) continue;
    for (const Span& v : found.values)
      if (v.line == k.line && v.begin > k.end) {
        meshValues.push_back(v);
        break;
      }
  }
  std::discrete_distribution<int> kinds(kWeights.begin(), kWeights.end());
  Kind kind = static_cast<Kind>(kinds(rng));
  if (content.empty() || found.values.empty()) kind = text.empty() ? Kind::InsertBytes : Kind::Truncate;
  if (kind == Kind::MeshPath && (meshValues.empty() || meshTargets.paths.empty())) kind = Kind::Extreme;
  if ((kind == Kind::Extreme || kind == Kind::WrongUnit || kind == Kind::BareNumber) && numeric.empty())
    kind = Kind::OtherType;
  if (kind == Kind::RenameKey && found.keys.empty()) kind = Kind::DeleteLine;

  const auto replaceSpan = [&](const Span& s, const std::string& with, const std::string& why) {
    const std::string old = lines[s.line].substr(s.begin, s.end - s.begin);
    lines[s.line].replace(s.begin, s.end - s.begin, with);
    description = lineTag(s.line) + ": `" + show(old) + "` -> `" + show(with) + "` (" + why + ")";
  };

  switch (kind) {
    case Kind::DeleteLine: {
      const std::size_t l = pick(content, rng);
      description = lineTag(l) + " deleted: `" + show(lines[l]) + "`";
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(l));
      break;
    }
    case Kind::DuplicateLine: {
      const std::size_t l = pick(content, rng);
      description = lineTag(l) + " duplicated: `" + show(lines[l]) + "`";
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(l), lines[l]);
      break;
    }
    case Kind::SwapLines: {
      const std::size_t a = pick(content, rng);
      std::size_t b = pick(content, rng);
      if (below(2, rng) == 0 && a + 1 < lines.size()) b = a + 1;  // neighbours, the likelier slip
      std::swap(lines[a], lines[b]);
      description = lineTag(a) + " and " + lineTag(b) + " swapped";
      break;
    }
    case Kind::Reindent: {
      const std::size_t l = pick(content, rng);
      const std::size_t indent = lines[l].find_first_not_of(' ');
      static const std::array<int, 7> kShifts = {-4, -2, -1, 1, 2, 4, -100};
      int shift = kShifts[below(kShifts.size(), rng)];
      if (indent == 0 && shift < 0) shift = -shift;  // a line at the margin can only go in
      const std::size_t to = shift < 0 ? indent - std::min<std::size_t>(indent, static_cast<std::size_t>(-shift))
                                       : indent + static_cast<std::size_t>(shift);
      lines[l] = std::string(to, ' ') + lines[l].substr(indent);
      description = lineTag(l) + " indented from " + std::to_string(indent) + " to " + std::to_string(to) + " spaces";
      break;
    }
    case Kind::OtherType: replaceSpan(pick(found.values, rng), pick(kOtherTypes, rng), "another type"); break;
    case Kind::Extreme: {
      const Span& s = pick(numeric, rng);
      const std::string value = lines[s.line].substr(s.begin, s.end - s.begin);
      const std::string unit = value.substr(numberLength(value));  // " mm", or ""
      const std::string number = pick(kExtremeNumbers, rng);
      replaceSpan(s, number + (below(3, rng) == 0 ? "" : unit), "extreme number");
      break;
    }
    case Kind::WrongUnit: {
      const Span& s = pick(numeric, rng);
      const std::string value = lines[s.line].substr(s.begin, s.end - s.begin);
      replaceSpan(s, value.substr(0, numberLength(value)) + " " + pick(kUnits, rng), "another unit");
      break;
    }
    case Kind::BareNumber: {
      const Span& s = pick(numeric, rng);
      const std::string value = lines[s.line].substr(s.begin, s.end - s.begin);
      replaceSpan(s, value.substr(0, numberLength(value)), "no unit");
      break;
    }
    case Kind::Truncate: {
      const std::string joined = joinLines(lines, finalNewline);
      const std::size_t at = below(joined.size() + 1, rng);
      description = "truncated at byte " + std::to_string(at) + " of " + std::to_string(joined.size());
      return joined.substr(0, at);
    }
    case Kind::InsertBytes: {
      std::string joined = joinLines(lines, finalNewline);
      const std::size_t at = below(joined.size() + 1, rng);
      std::string bytes;
      if (below(3, rng) == 0) {
        const std::size_t n = 1 + below(8, rng);
        for (std::size_t k = 0; k < n; ++k) bytes += static_cast<char>(below(256, rng));
      } else {
        bytes = pick(kInsertions, rng);
      }
      joined.insert(at, bytes);
      description = "inserted `" + show(bytes) + "` at byte " + std::to_string(at);
      return joined;
    }
    case Kind::RenameKey: {
      const Span& s = pick(found.keys, rng);
      replaceSpan(s, typo(lines[s.line].substr(s.begin, s.end - s.begin), rng), "key misspelt");
      break;
    }
    case Kind::MeshPath: replaceSpan(pick(meshValues, rng), pick(meshTargets.paths, rng), "mesh path"); break;
  }
  return joinLines(lines, finalNewline);
}

}  // namespace agridem_fuzz
