// yaml-cpp -> YamlNode, includes and merging.
#include "apps/yaml_tree.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "apps/input_file.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// yaml-cpp's node -> YamlNode. A key given twice in one map is refused here (yaml-cpp keeps
// both, and which one a reader then sees is an accident); the first is kept. `path` is the
// key path of `node`, for messages.
YamlNode convert(const YAML::Node& node, const std::string& file, const std::string& path,
                 std::vector<std::string>& errors) {
  YamlNode out;
  out.file = file;
  out.line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out.kind = YamlNode::Kind::Scalar;
      out.scalar = node.Scalar();
      break;
    case YAML::NodeType::Sequence:
      out.kind = YamlNode::Kind::Sequence;
      for (const YAML::Node& item : node)
        out.items.push_back(convert(item, file, path + "[" + std::to_string(out.items.size()) + "]", errors));
      break;
    case YAML::NodeType::Map: {
      out.kind = YamlNode::Kind::Map;
      std::vector<int> keyLines;  // of out.entries, for the message of a second copy
      for (const auto& kv : node) {
        const int keyLine = kv.first.Mark().line + 1;
        if (!kv.first.IsScalar()) {
          errors.push_back(file + ":" + std::to_string(keyLine) + ": " + (path.empty() ? "the top level" : path) +
                           ": a key must be a plain name, not a list or a map");
          continue;
        }
        const std::string& key = kv.first.Scalar();
        const std::string keyPath = path.empty() ? key : path + "." + key;
        bool twice = false;
        for (size_t i = 0; i < out.entries.size() && !twice; ++i) {
          if (out.entries[i].first != key) continue;
          twice = true;
          errors.push_back(file + ":" + std::to_string(keyLine) + ": key '" + keyPath + "' given twice (first at " +
                           file + ":" + std::to_string(keyLines[i]) + ")");
        }
        if (twice) continue;
        YamlNode value = convert(kv.second, file, keyPath, errors);
        // A key with no value ("key:") has no mark of its own; use the key's line.
        if (value.kind == YamlNode::Kind::Null) value.line = keyLine;
        out.entries.emplace_back(key, std::move(value));
        keyLines.push_back(keyLine);
      }
      break;
    }
    default:
      out.kind = YamlNode::Kind::Null;
      break;
  }
  return out;
}

// Records in the map `base` that `key` was removed (or left out) by a `~` at file:line.
void recordRemoved(YamlNode& base, const std::string& key, const std::string& file, int line) {
  for (YamlNode::Removed& r : base.removed)
    if (r.key == key) {
      r.file = file;
      r.line = line;
      return;
    }
  base.removed.push_back({key, file, line});
}

// `node` with every map entry that is null (`key: ~`, `key:`) taken out and remembered in its
// map's `removed`: a null with nothing under it is simply absent.
YamlNode withoutNulls(const YamlNode& node) {
  YamlNode out = node;
  if (out.kind == YamlNode::Kind::Sequence) {
    for (YamlNode& item : out.items) item = withoutNulls(item);
  } else if (out.kind == YamlNode::Kind::Map) {
    out.entries.clear();
    for (const auto& [key, value] : node.entries) {
      if (value.kind == YamlNode::Kind::Null) recordRemoved(out, key, value.file, value.line);
      else out.entries.emplace_back(key, withoutNulls(value));
    }
  }
  return out;
}

// Removes `key` from the map `base` (a `~` over it) and remembers where.
void removeKey(YamlNode& base, const std::string& key, const std::string& file, int line) {
  base.entries.erase(std::remove_if(base.entries.begin(), base.entries.end(),
                                    [&key](const auto& entry) { return entry.first == key; }),
                     base.entries.end());
  recordRemoved(base, key, file, line);
}

// Merges `over` into `base`: maps key by key, anything else replaces; a null in `over` (or a
// key `over` removed) removes the key from `base`.
void mergeInto(YamlNode& base, const YamlNode& over) {
  if (base.kind != YamlNode::Kind::Map || over.kind != YamlNode::Kind::Map) {
    base = withoutNulls(over);
    return;
  }
  for (const YamlNode::Removed& r : over.removed) removeKey(base, r.key, r.file, r.line);
  for (const auto& [key, value] : over.entries) {
    if (value.kind == YamlNode::Kind::Null) {
      removeKey(base, key, value.file, value.line);
      continue;
    }
    base.removed.erase(std::remove_if(base.removed.begin(), base.removed.end(),
                                      [&key](const YamlNode::Removed& r) { return r.key == key; }),
                       base.removed.end());
    bool found = false;
    for (auto& [baseKey, baseValue] : base.entries) {
      if (baseKey == key) {
        mergeInto(baseValue, value);
        found = true;
        break;
      }
    }
    if (!found) base.entries.emplace_back(key, withoutNulls(value));
  }
}

// Where each YAML document of a text starts (1-based line of its '---', or of its first token).
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<int> lines;
  void OnDocumentStart(const YAML::Mark& mark) override { lines.push_back(mark.line + 1); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The line of a second YAML document in `text`, or 0 when there is one document (or none).
// YAML::Load reads the first document and ignores the rest, so they are counted apart.
int secondDocumentLine(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  try {
    while (starts.lines.size() < 2 && parser.HandleNextDocument(starts)) {
    }
  } catch (const YAML::Exception& e) {
    // The first document parsed (YAML::Load said so): the error is in a later one.
    if (starts.lines.size() < 2) return e.mark.line + 1;
  }
  return starts.lines.size() > 1 ? starts.lines[1] : 0;
}

YamlDocument loadImpl(const std::string& text, const std::string& name, const std::string& baseDir,
                      std::vector<std::string>& errors, std::vector<std::string>& stack) {
  YamlDocument doc;
  doc.sources.emplace_back(name, text);
  YAML::Node yaml;
  try {
    yaml = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    errors.push_back(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    return doc;
  }
  if (const int second = secondDocumentLine(text); second > 0) {
    errors.push_back(name + ":" + std::to_string(second) +
                     ": a second YAML document ('---') is not allowed; one scenario per file");
    return doc;
  }
  YamlNode root = convert(yaml, name, "", errors);
  if (root.kind == YamlNode::Kind::Null) {
    root.kind = YamlNode::Kind::Map;
    root.line = 1;
  }
  if (root.kind != YamlNode::Kind::Map) {
    errors.push_back(name + ":" + std::to_string(root.line) +
                     ": the scenario must be a map of keys (materials:, parts:, solver:, ...)");
    doc.root = root;
    return doc;
  }
  // Includes first, in the order listed; then this file over them.
  YamlNode merged;
  merged.kind = YamlNode::Kind::Map;
  merged.file = name;
  merged.line = 1;
  std::vector<std::pair<std::string, YamlNode>> ownEntries;
  for (const auto& [key, value] : root.entries) {
    if (key != "include") {
      ownEntries.emplace_back(key, value);
      continue;
    }
    std::vector<const YamlNode*> names;
    if (value.kind == YamlNode::Kind::Scalar) names.push_back(&value);
    else if (value.kind == YamlNode::Kind::Sequence)
      for (const YamlNode& item : value.items) names.push_back(&item);
    for (const YamlNode* n : names) {
      const std::string where = name + ":" + std::to_string(n->line) + ": include = " + n->brief() + ": ";
      if (n->kind != YamlNode::Kind::Scalar || n->scalar.empty()) {
        errors.push_back(where + "must be a file name or a list of file names");
        continue;
      }
      const fs::path target = baseDir.empty() ? fs::path(n->scalar) : fs::path(baseDir) / n->scalar;
      const std::string label = target.lexically_normal().string();
      std::string includedText, reason;
      if (!readInputFile(target.string(), includedText, reason)) {
        errors.push_back(where + "cannot read " + label + ": " + reason);
        continue;
      }
      std::error_code ec;
      std::string canonical = fs::weakly_canonical(target, ec).string();
      if (ec) canonical = label;
      bool cycle = false;
      for (const std::string& s : stack) cycle = cycle || s == canonical;
      if (cycle) {
        errors.push_back(where + "include cycle (the file includes itself)");
        continue;
      }
      stack.push_back(canonical);
      YamlDocument sub = loadImpl(includedText, label, target.parent_path().string(), errors, stack);
      stack.pop_back();
      mergeInto(merged, sub.root);
      for (auto& s : sub.sources) doc.sources.push_back(std::move(s));
    }
    // "include: ~" includes nothing, as any null with nothing under it.
    if (value.kind == YamlNode::Kind::Map)
      errors.push_back(name + ":" + std::to_string(value.line) + ": include = " + value.brief() +
                       ": must be a file name or a list of file names");
  }
  YamlNode own = root;
  own.entries = std::move(ownEntries);
  mergeInto(merged, own);
  merged.file = name;
  merged.line = 1;
  doc.root = std::move(merged);
  return doc;
}

}  // namespace

const YamlNode* YamlNode::find(const std::string& key) const {
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

const YamlNode::Removed* YamlNode::findRemoved(const std::string& key) const {
  for (const Removed& r : removed)
    if (r.key == key) return &r;
  return nullptr;
}

std::string YamlNode::brief() const {
  switch (kind) {
    case Kind::Scalar: return scalar;
    case Kind::Sequence: {
      std::string out = "[";
      for (size_t i = 0; i < items.size(); ++i) {
        if (i > 0) out += ", ";
        out += items[i].kind == Kind::Scalar ? items[i].scalar : items[i].brief();
        if (out.size() > 60) {
          out += ", ...";
          break;
        }
      }
      return out + "]";
    }
    case Kind::Map: return "{...}";
    case Kind::Null: return "(empty)";
  }
  return "";
}

YamlDocument loadYamlDocument(const std::string& path, std::vector<std::string>& errors) {
  std::string text, reason;
  if (!readInputFile(path, text, reason)) {
    errors.push_back(path + ": cannot read the file: " + reason);
    return {};
  }
  std::vector<std::string> stack;
  std::error_code ec;
  std::string canonical = fs::weakly_canonical(path, ec).string();
  stack.push_back(ec ? fs::path(path).lexically_normal().string() : canonical);
  return loadImpl(text, path, fs::path(path).parent_path().string(), errors, stack);
}

YamlDocument loadYamlText(const std::string& text, const std::string& name,
                          const std::string& baseDir, std::vector<std::string>& errors) {
  std::vector<std::string> stack;
  return loadImpl(text, name, baseDir, errors, stack);
}

std::string sourceLocation(const std::string& file, int line) {
  const bool option = file.size() > 2 && file.compare(0, 2, "--") == 0;
  return file + (option ? " " : ":") + std::to_string(line);
}

bool splitKeyPath(const std::string& path, std::vector<KeyPathSegment>& segments, std::string& error) {
  segments.clear();
  size_t i = 0;
  bool expectKey = true;
  while (i < path.size()) {
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      const std::string digits = close == std::string::npos ? "" : path.substr(i + 1, close - i - 1);
      if (segments.empty() || digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
          digits.size() > 6) {
        error = "key path \"" + path + "\": a list index must be [0], [1], ... after a key";
        return false;
      }
      segments.push_back({"", std::stoi(digits)});
      i = close + 1;
      expectKey = false;
      continue;
    }
    if (path[i] == '.') {
      if (expectKey) break;  // an empty key: reported below
      ++i;
      expectKey = true;
      continue;
    }
    if (!expectKey) {
      error = "key path \"" + path + "\": expected '.' or '[' after ']'";
      return false;
    }
    size_t end = i;
    while (end < path.size() && path[end] != '.' && path[end] != '[') ++end;
    segments.push_back({path.substr(i, end - i), -1});
    i = end;
    expectKey = false;
  }
  if (segments.empty() || expectKey) {
    error = "key path \"" + path + "\": must be keys joined by '.', e.g. solver.duration";
    return false;
  }
  return true;
}

namespace {

// A value written as a list, as a scenario file writes one: "[0, 0, 1 mm]".
bool isListText(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  return first != std::string::npos && text[first] == '[';
}

void placeAt(YamlNode& node, const std::string& file, int line) {
  node.file = file;
  node.line = line;
  for (YamlNode& item : node.items) placeAt(item, file, line);
  for (auto& entry : node.entries) placeAt(entry.second, file, line);
}

// What follows the list's closing bracket in `text` (yaml-cpp reads "[0, 0, 1] mm" as the list
// and drops the rest), or "" when nothing does; brackets inside quotes are not counted.
std::string textAfterList(const std::string& text) {
  int depth = 0;
  char quote = 0;
  for (size_t i = text.find('['); i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && --depth == 0) {
      const size_t rest = text.find_first_not_of(" \t", i + 1);
      return rest == std::string::npos ? "" : text.substr(rest);
    }
  }
  return "";  // not closed: yaml-cpp says so
}

// `o.value` read as a YAML list, every node of it located at the override; false (and the
// reason) when the text is not one list.
bool readListValue(const KeyOverride& o, const std::string& path, YamlNode& list, std::string& error) {
  const std::string rule = "not a list as a scenario file writes one (e.g. [0, 0, 1 mm], a unit with each value)";
  YAML::Node yaml;
  try {
    yaml = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    error = rule + ": " + e.msg;
    return false;
  }
  if (const std::string rest = textAfterList(o.value); !rest.empty()) {
    error = rule + ": \"" + rest + "\" after the closing bracket";
    return false;
  }
  if (!yaml.IsSequence()) {
    error = rule;
    return false;
  }
  std::vector<std::string> problems;
  list = convert(yaml, o.file, path, problems);
  if (!problems.empty()) {
    error = problems.front().substr(problems.front().find(": ") + 2);
    return false;
  }
  placeAt(list, o.file, o.line);
  return true;
}

}  // namespace

bool applyOverride(YamlNode& root, const KeyOverride& o, std::string& error) {
  std::vector<KeyPathSegment> segments;
  if (!splitKeyPath(o.path, segments, error)) return false;
  YamlNode* node = &root;
  std::string walked;
  for (const KeyPathSegment& seg : segments) {
    if (seg.index >= 0) {
      if (node->kind != YamlNode::Kind::Sequence) {
        error = walked + " is not a list: cannot take item [" + std::to_string(seg.index) + "]";
        return false;
      }
      if (static_cast<size_t>(seg.index) >= node->items.size()) {
        error = walked + " has " + std::to_string(node->items.size()) + " items: no item [" +
                std::to_string(seg.index) + "]";
        return false;
      }
      node = &node->items[static_cast<size_t>(seg.index)];
      walked.append(1, '[').append(std::to_string(seg.index)).append(1, ']');
      continue;
    }
    if (node->kind == YamlNode::Kind::Null) {
      // A key given without a value ("output:"), or a map created on the way.
      node->kind = YamlNode::Kind::Map;
      node->file = o.file;
      node->line = o.line;
    }
    if (node->kind != YamlNode::Kind::Map) {
      error = (walked.empty() ? std::string("the top level") : walked + " = " + node->brief()) +
              " is not a map: cannot hold the key \"" + seg.key + "\"";
      return false;
    }
    YamlNode* child = nullptr;
    for (auto& [k, v] : node->entries)
      if (k == seg.key) child = &v;
    if (child == nullptr) {
      YamlNode created;
      created.file = o.file;
      created.line = o.line;
      node->entries.emplace_back(seg.key, std::move(created));
      child = &node->entries.back().second;
    }
    node = child;
    walked += (walked.empty() ? "" : ".") + seg.key;
  }
  if (isListText(o.value)) {
    // A whole list (a position, a vector): it takes the place of what the file has there, as
    // the same text in the file would; the reader then checks its length, units and values.
    if (node->kind == YamlNode::Kind::Map) {
      error = walked + " = " + node->brief() + " is a map: a list cannot take its place";
      return false;
    }
    YamlNode list;
    if (!readListValue(o, walked, list, error)) return false;
    *node = std::move(list);
    return true;
  }
  if (node->kind == YamlNode::Kind::Map || node->kind == YamlNode::Kind::Sequence) {
    error = walked + " = " + node->brief() + " is not a single value: give the path of one value in it, or the "
            "whole list as the file writes it (e.g. [0, 0, 1 mm])";
    return false;
  }
  node->kind = YamlNode::Kind::Scalar;
  node->scalar = o.value;
  node->file = o.file;
  node->line = o.line;
  return true;
}

bool isNullText(const std::string& text) {
  return text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL";
}

bool removeAtKeyPath(YamlNode& root, const KeyOverride& o, std::string& error) {
  std::vector<KeyPathSegment> segments;
  if (!splitKeyPath(o.path, segments, error)) return false;
  if (segments.back().index >= 0) {
    error = "only a map key can be removed with ~, not a list item";
    return false;
  }
  YamlNode* node = &root;
  std::string walked;
  for (size_t i = 0; i + 1 < segments.size(); ++i) {
    const KeyPathSegment& seg = segments[i];
    if (seg.index >= 0) {
      if (node->kind != YamlNode::Kind::Sequence || static_cast<size_t>(seg.index) >= node->items.size()) {
        error = walked + " has no item [" + std::to_string(seg.index) + "]";
        return false;
      }
      node = &node->items[static_cast<size_t>(seg.index)];
      walked.append(1, '[').append(std::to_string(seg.index)).append(1, ']');
      continue;
    }
    if (node->kind != YamlNode::Kind::Map) {
      error = (walked.empty() ? std::string("the top level") : walked + " = " + node->brief()) +
              " is not a map: cannot hold the key \"" + seg.key + "\"";
      return false;
    }
    YamlNode* child = nullptr;
    for (auto& [k, v] : node->entries)
      if (k == seg.key) child = &v;
    if (child == nullptr) return true;  // nothing there to remove
    node = child;
    walked += (walked.empty() ? "" : ".") + seg.key;
  }
  if (node->kind != YamlNode::Kind::Map) {
    error = (walked.empty() ? std::string("the top level") : walked + " = " + node->brief()) +
            " is not a map: cannot hold the key \"" + segments.back().key + "\"";
    return false;
  }
  removeKey(*node, segments.back().key, o.file, o.line);
  return true;
}

const YamlNode* findKeyPath(const YamlNode& root, const std::string& path) {
  std::vector<KeyPathSegment> segments;
  std::string error;
  if (!splitKeyPath(path, segments, error)) return nullptr;
  const YamlNode* node = &root;
  for (const KeyPathSegment& seg : segments) {
    if (seg.index >= 0) {
      if (node->kind != YamlNode::Kind::Sequence || static_cast<size_t>(seg.index) >= node->items.size())
        return nullptr;
      node = &node->items[static_cast<size_t>(seg.index)];
    } else {
      node = node->find(seg.key);
      if (node == nullptr) return nullptr;
    }
  }
  return node;
}

namespace {

void emit(YAML::Emitter& out, const YamlNode& n) {
  switch (n.kind) {
    case YamlNode::Kind::Null: out << YAML::Null; break;
    case YamlNode::Kind::Scalar: out << n.scalar; break;
    case YamlNode::Kind::Sequence: {
      // A vector ([0, 0, -1 m/s]) on one line, as people write it.
      bool scalars = true;
      for (const YamlNode& item : n.items) scalars = scalars && item.kind == YamlNode::Kind::Scalar;
      if (scalars) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const YamlNode& item : n.items) emit(out, item);
      out << YAML::EndSeq;
      break;
    }
    case YamlNode::Kind::Map:
      out << YAML::BeginMap;
      for (const auto& [k, v] : n.entries) {
        out << YAML::Key << k << YAML::Value;
        emit(out, v);
      }
      out << YAML::EndMap;
      break;
  }
}

}  // namespace

std::string toYamlText(const YamlNode& root) {
  YAML::Emitter out;
  emit(out, root);
  return std::string(out.c_str()) + "\n";
}

}  // namespace app
