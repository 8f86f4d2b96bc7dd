// Small helpers for reading YAML configuration with precise error messages
// (file:line:key). Shared by every loader of the project.
#pragma once

#include "common/config_error.hpp"
#include <Eigen/Core>

#include <yaml-cpp/yaml.h>

#include <functional>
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
  Eigen::Vector3d vec3() const;
  std::vector<double> numbers(std::size_t expected = 0) const;
  double numberOr(const std::string& k, double fallback) const { return has(k) ? child(k).number() : fallback; }
};

/// "file:line: key" of every mapping key of the document that no loader looked at
/// (a typo, or a key of another version), except those under `ignore` (top-level
/// sections read by another program). Call after loading.
std::vector<std::string> unusedKeys(const Ctx& root, const std::vector<std::string>& ignore = {});
/// "file:line: key: given twice (also at line L) …" of every key given twice in one mapping
/// (yaml-cpp keeps the first silently; the message says which line is used).
std::vector<std::string> duplicateKeys(const Ctx& root);

/// Where the loaders' key warnings go. Default: stderr, "stewart: warning: MESSAGE".
/// Tests (and programs with their own log) install their own; returns the previous sink.
using WarningSink = std::function<void(const std::string&)>;
WarningSink setWarningSink(WarningSink sink);
/// Sends one warning to the sink (thread-safe).
void warn(const std::string& message);
/// duplicateKeys() then unusedKeys(root, ignore), each through warn(): every loader calls this
/// after reading a document, so that a typo or a key given twice is never silently accepted.
void warnKeys(const Ctx& root, const std::vector<std::string>& ignore = {});

/// Collects the warnings sent while it lives (instead of the sink before it), e.g. to show
/// them in a status or to check them in a test; restores the previous sink when destroyed.
class WarningCollector {
 public:
  WarningCollector() : previous_(setWarningSink([this](const std::string& m) { messages_.push_back(m); })) {}
  ~WarningCollector() { setWarningSink(std::move(previous_)); }
  WarningCollector(const WarningCollector&) = delete;
  WarningCollector& operator=(const WarningCollector&) = delete;
  const std::vector<std::string>& messages() const { return messages_; }
  /// The messages, one a line (for test output).
  std::string text() const {
    std::string t;
    for (const auto& m : messages_) t += m + "\n";
    return t;
  }

 private:
  std::vector<std::string> messages_;
  WarningSink previous_;
};

/// Whole file as text; throws ConfigError when it cannot be read.
std::string readTextFile(const std::string& path);

/// Parses a file; syntax errors become ConfigError with file:line:column.
Ctx loadFile(const std::string& path);
/// Parses text (for tests); `name` stands in for the file name.
Ctx loadString(const std::string& text, const std::string& name);

}  // namespace stewart::yaml
