// yaml-cpp -> YamlNode, includes and merging.
#include "apps/yaml_tree.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace app {
namespace {

namespace fs = std::filesystem;

YamlNode convert(const YAML::Node& node, const std::string& file) {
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
      for (const YAML::Node& item : node) out.items.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      out.kind = YamlNode::Kind::Map;
      for (const auto& kv : node) {
        YamlNode value = convert(kv.second, file);
        // A key with no value ("key:") has no mark of its own; use the key's line.
        if (value.kind == YamlNode::Kind::Null) value.line = kv.first.Mark().line + 1;
        out.entries.emplace_back(kv.first.Scalar(), std::move(value));
      }
      break;
    default:
      out.kind = YamlNode::Kind::Null;
      break;
  }
  return out;
}

// Merges `over` into `base`: maps key by key, anything else replaces.
void mergeInto(YamlNode& base, const YamlNode& over) {
  if (base.kind != YamlNode::Kind::Map || over.kind != YamlNode::Kind::Map) {
    base = over;
    return;
  }
  for (const auto& [key, value] : over.entries) {
    bool found = false;
    for (auto& [baseKey, baseValue] : base.entries) {
      if (baseKey == key) {
        mergeInto(baseValue, value);
        found = true;
        break;
      }
    }
    if (!found) base.entries.emplace_back(key, value);
  }
}

YamlDocument loadImpl(const std::string& text, const std::string& name, const std::string& baseDir,
                      std::vector<std::string>& errors, std::vector<std::string>& stack);

YamlDocument loadFileImpl(const std::string& path, const std::string& label,
                          std::vector<std::string>& errors, std::vector<std::string>& stack) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors.push_back(label + ": cannot read the file");
    return {};
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return loadImpl(buffer.str(), label, fs::path(path).parent_path().string(), errors, stack);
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
  YamlNode root = convert(yaml, name);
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
      if (n->kind != YamlNode::Kind::Scalar || n->scalar.empty()) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->brief() +
                         ": must be a file name or a list of file names");
        continue;
      }
      const fs::path target = baseDir.empty() ? fs::path(n->scalar) : fs::path(baseDir) / n->scalar;
      const std::string label = target.lexically_normal().string();
      std::error_code ec;
      const std::string canonical = fs::weakly_canonical(target, ec).string();
      bool cycle = false;
      for (const std::string& s : stack) cycle = cycle || s == canonical;
      if (cycle) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->scalar +
                         ": include cycle (the file includes itself)");
        continue;
      }
      if (!fs::is_regular_file(target)) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->scalar +
                         ": file not found (" + label + ")");
        continue;
      }
      stack.push_back(canonical);
      YamlDocument sub = loadFileImpl(target.string(), label, errors, stack);
      stack.pop_back();
      mergeInto(merged, sub.root);
      for (auto& s : sub.sources) doc.sources.push_back(std::move(s));
    }
    if (value.kind != YamlNode::Kind::Scalar && value.kind != YamlNode::Kind::Sequence)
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
  std::vector<std::string> stack;
  std::error_code ec;
  stack.push_back(fs::weakly_canonical(path, ec).string());
  return loadFileImpl(path, path, errors, stack);
}

YamlDocument loadYamlText(const std::string& text, const std::string& name,
                          const std::string& baseDir, std::vector<std::string>& errors) {
  std::vector<std::string> stack;
  return loadImpl(text, name, baseDir, errors, stack);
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
  if (node->kind == YamlNode::Kind::Map || node->kind == YamlNode::Kind::Sequence) {
    error = walked + " = " + node->brief() + " is not a single value: give the path of one value in it";
    return false;
  }
  node->kind = YamlNode::Kind::Scalar;
  node->scalar = o.value;
  node->file = o.file;
  node->line = o.line;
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
