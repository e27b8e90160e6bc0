// Mesh mutations. Binary STL: an 80-byte header, a uint32 triangle count, then 50 bytes a
// triangle (normal, three vertices as float32 x, y, z, a uint16 attribute), little-endian.
#include "tests/fuzz/mesh_mutator.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "tests/fuzz/yaml_mutator.h"

namespace agridem_fuzz {
namespace {

constexpr std::size_t kStlHeader = 84;
constexpr std::size_t kStlTriangle = 50;

std::size_t below(std::size_t n, std::mt19937_64& rng) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); }

std::uint32_t readU32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
void writeU32(std::string& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, sizeof v); }
void writeF32(std::string& b, std::size_t at, float v) { std::memcpy(b.data() + at, &v, sizeof v); }

// Offset of vertex `k` (0..2) of triangle `t` in a binary STL.
std::size_t vertexAt(std::size_t t, std::size_t k) { return kStlHeader + kStlTriangle * t + 12 + 12 * k; }

const std::array<float, 9> kOddFloats = {std::numeric_limits<float>::quiet_NaN(),
                                         std::numeric_limits<float>::infinity(),
                                         -std::numeric_limits<float>::infinity(),
                                         std::numeric_limits<float>::max(),
                                         -std::numeric_limits<float>::max(),
                                         1e30f,
                                         std::numeric_limits<float>::denorm_min(),
                                         -0.0f,
                                         1e-38f};
const std::array<const char*, 11> kOddNumbers = {"nan", "inf", "-inf", "1e39", "-1e38", "3.4e38", "1e-45", "abc",
                                                 "", "1e999999", "0x1p3"};

std::string randomBytes(std::string bytes, std::mt19937_64& rng, std::string& description) {
  if (bytes.empty()) bytes.push_back('x');
  const std::size_t n = 1 + below(16, rng);
  for (std::size_t k = 0; k < n; ++k) bytes[below(bytes.size(), rng)] = static_cast<char>(below(256, rng));
  // (Built by append: GCC 12's -Wrestrict misfires on `std::string + "literal"` at -O3.)
  description = std::to_string(n);
  description.append(" random bytes overwritten");
  return bytes;
}

std::string truncated(const std::string& bytes, std::mt19937_64& rng, std::string& description) {
  const std::size_t at = below(bytes.size() + 1, rng);
  description = "truncated at byte " + std::to_string(at) + " of " + std::to_string(bytes.size());
  return bytes.substr(0, at);
}

std::string floatText(float v) {
  std::ostringstream s;
  s << static_cast<double>(v);
  return s.str();
}

std::string mutateBinaryStl(std::string b, std::mt19937_64& rng, std::string& description) {
  const std::size_t count = b.size() >= kStlHeader ? readU32(b, 80) : 0;
  if (count == 0 || b.size() < kStlHeader + kStlTriangle * count) return randomBytes(b, rng, description);
  const std::size_t t = below(count, rng);
  const std::string tri = "triangle " + std::to_string(t);
  switch (below(10, rng)) {
    case 0: return truncated(b, rng, description);
    case 1: return randomBytes(b, rng, description);
    case 2: {  // an odd coordinate
      const std::size_t k = below(3, rng), c = below(3, rng);
      const float v = kOddFloats[below(kOddFloats.size(), rng)];
      writeF32(b, vertexAt(t, k) + 4 * c, v);
      description = tri + " vertex " + std::to_string(k) + " " + "xyz"[c] + " = " + floatText(v);
      return b;
    }
    case 3: {  // flipped: two corners swapped
      std::array<char, 12> tmp{};
      std::memcpy(tmp.data(), b.data() + vertexAt(t, 1), 12);
      std::memcpy(b.data() + vertexAt(t, 1), b.data() + vertexAt(t, 2), 12);
      std::memcpy(b.data() + vertexAt(t, 2), tmp.data(), 12);
      description = tri + " flipped";
      return b;
    }
    case 4: {  // degenerate: a corner on another
      std::memcpy(b.data() + vertexAt(t, 1), b.data() + vertexAt(t, 0), 12);
      description = tri + " made degenerate (corner 1 on corner 0)";
      return b;
    }
    case 5: {  // duplicated
      b += b.substr(kStlHeader + kStlTriangle * t, kStlTriangle);
      writeU32(b, 80, static_cast<std::uint32_t>(count + 1));
      description = tri + " duplicated";
      return b;
    }
    case 6: {  // removed: an open surface
      b.erase(kStlHeader + kStlTriangle * t, kStlTriangle);
      writeU32(b, 80, static_cast<std::uint32_t>(count - 1));
      description = tri + " removed (open surface)";
      return b;
    }
    case 7: {  // the header's count wrong
      static const std::array<std::uint32_t, 6> kCounts = {0, 1, 0xffffffffu, 0x7fffffffu, 1000000, 0};
      std::uint32_t wrong = kCounts[below(kCounts.size(), rng)];
      if (below(2, rng) == 0) wrong = static_cast<std::uint32_t>(below(2, rng) == 0 ? count + 1 : count - 1);
      writeU32(b, 80, wrong);
      description = "header's triangle count " + std::to_string(count) + " -> " + std::to_string(wrong);
      return b;
    }
    case 8: {  // every coordinate scaled by a huge factor
      for (std::size_t s = 0; s < count; ++s)
        for (std::size_t k = 0; k < 3; ++k)
          for (std::size_t c = 0; c < 3; ++c) {
            float v = 0.0f;
            std::memcpy(&v, b.data() + vertexAt(s, k) + 4 * c, sizeof v);
            writeF32(b, vertexAt(s, k) + 4 * c, v * 1e30f);
          }
      description = "every coordinate times 1e30";
      return b;
    }
    default: {  // the header says "solid": an ASCII reader may take it
      std::memcpy(b.data(), "solid ", 6);
      description = "header starts with \"solid \"";
      return b;
    }
  }
}

std::string joinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

std::vector<std::size_t> linesStartingWith(const std::vector<std::string>& lines, const std::string& word) {
  std::vector<std::size_t> out;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const std::size_t first = lines[l].find_first_not_of(" \t");
    if (first != std::string::npos && lines[l].compare(first, word.size(), word) == 0) out.push_back(l);
  }
  return out;
}

// Replaces the n-th space-separated word (0: the keyword) of `line`.
std::string withWord(const std::string& line, std::size_t n, const std::string& word) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  if (n >= words.size()) return line;
  words[n] = word;
  const std::size_t indent = line.find_first_not_of(" \t");
  std::string out = line.substr(0, indent == std::string::npos ? 0 : indent);
  for (std::size_t k = 0; k < words.size(); ++k) out += (k == 0 ? "" : " ") + words[k];
  return out;
}


// One coordinate of a random vertex line (text STL `vertex x y z`, OBJ `v x y z`) set to an odd
// number (kOddNumbers); returns what was done.
std::string oddCoordinate(std::vector<std::string>& lines, const std::vector<std::size_t>& vertices,
                          std::mt19937_64& rng) {
  const std::size_t l = vertices[below(vertices.size(), rng)];
  const std::string number = kOddNumbers[below(kOddNumbers.size(), rng)];
  const std::size_t c = 1 + below(3, rng);
  lines[l] = withWord(lines[l], c, number);
  return "line " + std::to_string(l + 1) + ": coordinate " + std::to_string(c) + " = `" + number + "`";
}

std::string mutateAsciiStl(const std::string& text, std::mt19937_64& rng, std::string& description) {
  std::vector<std::string> lines = splitLines(text);
  const std::vector<std::size_t> vertices = linesStartingWith(lines, "vertex");
  const std::vector<std::size_t> facets = linesStartingWith(lines, "facet");
  if (vertices.size() < 3 || facets.empty()) return randomBytes(text, rng, description);
  const std::size_t f = below(facets.size(), rng);
  const std::size_t first = facets[f];
  std::size_t last = first;
  while (last < lines.size() && lines[last].find("endfacet") == std::string::npos) ++last;
  if (last == lines.size()) return truncated(text, rng, description);
  const std::string facet = "facet " + std::to_string(f) + " (line " + std::to_string(first + 1) + ")";
  switch (below(8, rng)) {
    case 0: return truncated(text, rng, description);
    case 1: return randomBytes(text, rng, description);
    case 2:
      description = oddCoordinate(lines, vertices, rng);
      break;
    case 3:
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(first), lines.begin() + static_cast<std::ptrdiff_t>(last + 1));
      description = facet + " removed (open surface)";
      break;
    case 4: {
      const std::vector<std::string> copy(lines.begin() + static_cast<std::ptrdiff_t>(first),
                                          lines.begin() + static_cast<std::ptrdiff_t>(last + 1));
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(last + 1), copy.begin(), copy.end());
      description = facet + " duplicated";
      break;
    }
    case 5:
    case 6: {
      std::vector<std::size_t> own;
      for (std::size_t l = first; l <= last; ++l)
        if (lines[l].find("vertex") != std::string::npos) own.push_back(l);
      if (own.size() < 3) return randomBytes(text, rng, description);
      if (below(2, rng) == 0) {
        std::swap(lines[own[1]], lines[own[2]]);
        description = facet + " flipped";
      } else {
        lines[own[1]] = lines[own[0]];
        description = facet + " made degenerate";
      }
      break;
    }
    default: {
      const std::size_t l = below(lines.size(), rng);
      description = "line " + std::to_string(l + 1) + " deleted: `" + lines[l] + "`";
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(l));
      break;
    }
  }
  return joinLines(lines);
}

std::string mutateObj(const std::string& text, std::mt19937_64& rng, std::string& description) {
  std::vector<std::string> lines = splitLines(text);
  const std::vector<std::size_t> vertices = linesStartingWith(lines, "v ");
  const std::vector<std::size_t> faces = linesStartingWith(lines, "f ");
  if (vertices.empty() || faces.empty()) return randomBytes(text, rng, description);
  const std::size_t f = faces[below(faces.size(), rng)];
  const std::string at = "line " + std::to_string(f + 1);
  switch (below(9, rng)) {
    case 0: return truncated(text, rng, description);
    case 1: return randomBytes(text, rng, description);
    case 2:
      description = oddCoordinate(lines, vertices, rng);
      break;
    case 3: {
      static const std::array<const char*, 7> kIndices = {"0", "-1", "99999", "-99999", "a", "4294967296", "1/2/3/4"};
      const std::string index = kIndices[below(kIndices.size(), rng)];
      lines[f] = withWord(lines[f], 1 + below(3, rng), index);
      description = at + ": a face index = `" + index + "`";
      break;
    }
    case 4:
      description = at + " (a face) removed (open surface)";
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(f));
      break;
    case 5:
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(f), lines[f]);
      description = at + " (a face) duplicated";
      break;
    case 6: {
      std::istringstream in(lines[f]);
      std::vector<std::string> words;
      for (std::string w; in >> w;) words.push_back(w);
      if (words.size() >= 4) lines[f] = "f " + words[1] + " " + words[3] + " " + words[2];
      description = at + " (a face) flipped";
      break;
    }
    case 7: {
      std::istringstream in(lines[f]);
      std::vector<std::string> words;
      for (std::string w; in >> w;) words.push_back(w);
      if (words.size() >= 4) lines[f] = "f " + words[1] + " " + words[1] + " " + words[2];
      description = at + " (a face) made degenerate";
      break;
    }
    default: {
      const std::size_t l = vertices[below(vertices.size(), rng)];
      description = "line " + std::to_string(l + 1) + " (a vertex) deleted: the later indices shift";
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(l));
      break;
    }
  }
  return joinLines(lines);
}

}  // namespace

MeshFormat meshFormatOf(const std::string& name, const std::string& bytes) {
  if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".obj") == 0) return MeshFormat::Obj;
  if (bytes.size() >= kStlHeader && bytes.size() == kStlHeader + kStlTriangle * readU32(bytes, 80))
    return MeshFormat::BinaryStl;
  return MeshFormat::AsciiStl;
}

std::string mutateMesh(const std::string& bytes, MeshFormat format, std::mt19937_64& rng, std::string& description) {
  switch (format) {
    case MeshFormat::BinaryStl: return mutateBinaryStl(bytes, rng, description);
    case MeshFormat::AsciiStl: return mutateAsciiStl(bytes, rng, description);
    case MeshFormat::Obj: return mutateObj(bytes, rng, description);
  }
  return bytes;
}

}  // namespace agridem_fuzz
