// A YAML document as a plain tree that remembers, for every node, the file and line it came
// from, so that messages still name the right file after includes are merged. Only
// yaml_tree.cpp sees yaml-cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace app {

/// One node of a loaded YAML document.
struct YamlNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;                                     ///< Kind::Scalar: the text as written
  std::vector<YamlNode> items;                            ///< Kind::Sequence
  std::vector<std::pair<std::string, YamlNode>> entries;  ///< Kind::Map, in file order
  std::string file;                                       ///< file the node was read from
  int line = 0;                                           ///< 1-based line in `file`

  /// Map entry by key, or nullptr.
  const YamlNode* find(const std::string& key) const;
  /// Short text of the node for messages: the scalar, "[...]" or "{...}".
  std::string brief() const;
};

/// A loaded scenario: the merged tree, and the text of every file read (main file first).
struct YamlDocument {
  YamlNode root;
  std::vector<std::pair<std::string, std::string>> sources;  ///< (file, text)
};

/// Reads `path` and its includes. A top-level key `include` (a file name or a list of them,
/// relative to the including file) loads those files first; the including file's keys are then
/// merged over them: maps merge key by key at every depth, any other value replaces.
/// Problems (unreadable file, YAML syntax, include cycle, bad include value) are appended to
/// `errors` as `file:line: rule`; the tree is then partial.
YamlDocument loadYamlDocument(const std::string& path, std::vector<std::string>& errors);

/// Same, from text in memory (`name` labels messages; includes are relative to `baseDir`).
YamlDocument loadYamlText(const std::string& text, const std::string& name,
                          const std::string& baseDir, std::vector<std::string>& errors);

}  // namespace app
