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

  /// A map key set to `~` (YAML null): absent from `entries`, remembered where it was written
  /// so that a required key removed this way is reported at the line of the `~`.
  struct Removed {
    std::string key;
    std::string file;
    int line = 0;
  };
  std::vector<Removed> removed;                           ///< Kind::Map: keys removed by `~`

  /// Where `key` was removed by `~` in this map, or nullptr.
  const Removed* findRemoved(const std::string& key) const;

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
/// merged over them: maps merge key by key at every depth, any other value replaces, and a
/// key set to `~` (null) removes what the includes gave it (a null with nothing under it is
/// simply absent). Problems (unreadable file with the system's reason, YAML syntax, a key
/// given twice in one map of one file, a second YAML document, include cycle, bad include
/// value) are appended to `errors` as `file:line: rule`; the tree is then partial.
YamlDocument loadYamlDocument(const std::string& path, std::vector<std::string>& errors);

/// Same, from text in memory (`name` labels messages; includes are relative to `baseDir`).
YamlDocument loadYamlText(const std::string& text, const std::string& name,
                          const std::string& baseDir, std::vector<std::string>& errors);

/// One value set by its key path, over a loaded tree: `solver.duration = 8 ms`, or into a list,
/// `specimen.particles[0].velocity[2] = -1 m/s`. The set node remembers `file` and `line`
/// (where the override was written: a study file, a command line), so that the scenario's own
/// validation names that place for a bad value or an unknown key.
struct KeyOverride {
  std::string path;   ///< map keys joined by '.', list items as [i] (0-based)
  std::string value;  ///< scalar text as it would be written in the file, e.g. "8 ms"
  std::string file;
  int line = 0;
};

/// "file:line" of a place in the input, for messages. A value given on the command line has
/// the option as its file and its position as the line (the 2nd `--set`: file "--set", line 2)
/// and reads "--set 2".
std::string sourceLocation(const std::string& file, int line);

/// One segment of a key path: a map key, or a list index when `key` is empty.
struct KeyPathSegment {
  std::string key;
  int index = -1;
};

/// Splits a key path ("a.b[0].c"); returns false with `error` set to the rule broken.
bool splitKeyPath(const std::string& path, std::vector<KeyPathSegment>& segments, std::string& error);

/// Sets `o.value` at `o.path` in `root`. Missing map keys (and maps on the way) are created,
/// so that a key the file leaves at its default can be varied; whether the key exists in the
/// schema is the scenario validation's question. A list index must name an existing item, and
/// a segment cannot go through a scalar. Returns false with `error` set to the rule otherwise.
bool applyOverride(YamlNode& root, const KeyOverride& o, std::string& error);

/// True for the texts YAML reads as null in a plain scalar: "~", "null", "Null", "NULL" and "".
bool isNullText(const std::string& text);

/// Removes the map key at `o.path` from `root` as a `key: ~` written at (o.file, o.line) would
/// (docs/scenarios.md, "Includes"): the key is then absent, and remembered there for messages.
/// A key already absent is fine; the path must end in a map key and may not go through a
/// scalar or past the end of a list. Returns false with `error` set to the rule otherwise.
bool removeAtKeyPath(YamlNode& root, const KeyOverride& o, std::string& error);

/// The node at `path`, or nullptr.
const YamlNode* findKeyPath(const YamlNode& root, const std::string& path);

/// YAML text of a tree (block style, scalars quoted where needed), for generated files.
std::string toYamlText(const YamlNode& root);

}  // namespace app
