// Small helpers for reading YAML configuration with precise error messages
// (file:line:key). Shared by every loader of the project.
#pragma once

#include "kinematics/config_error.hpp"
#include "kinematics/types.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace stewart::yaml {

/// A node together with where it came from, for error messages.
struct Ctx {
  std::string file;
  std::string key;  ///< dotted path, e.g. "limits.stroke_mm"
  YAML::Node node;
  /// Dotted paths of every key a loader looked at (child() or has()), shared by all
  /// Ctx of one document: what is left is unknown to the loader (unusedKeys()).
  std::shared_ptr<std::set<std::string>> used = std::make_shared<std::set<std::string>>();

  Ctx child(const std::string& k) const;
  Ctx at(std::size_t i) const;
  bool has(const std::string& k) const {
    used->insert(path(k));
    return node.IsMap() && node[k].IsDefined() && !node[k].IsNull();
  }
  std::string path(const std::string& k) const { return key.empty() ? k : key + "." + k; }
  int line() const;  ///< 1-based; 0 when unknown
  [[noreturn]] void fail(const std::string& what) const;

  double number() const;
  std::string string() const;
  Vec3 vec3() const;
  std::vector<double> numbers(std::size_t expected = 0) const;
  double numberOr(const std::string& k, double fallback) const { return has(k) ? child(k).number() : fallback; }
};

/// "file:line: key" of every mapping key of the document that no loader looked at
/// (a typo, or a key of another version), except those under `ignore` (top-level
/// sections read by another program). Call after loading.
std::vector<std::string> unusedKeys(const Ctx& root, const std::vector<std::string>& ignore = {});
/// "file:line: key (also at line L)" of every key given twice in one mapping (yaml-cpp
/// keeps one of them silently).
std::vector<std::string> duplicateKeys(const Ctx& root);

/// Whole file as text; throws ConfigError when it cannot be read.
std::string readTextFile(const std::string& path);

/// Parses a file; syntax errors become ConfigError with file:line:column.
Ctx loadFile(const std::string& path);
/// Parses text (for tests); `name` stands in for the file name.
Ctx loadString(const std::string& text, const std::string& name);

}  // namespace stewart::yaml
