#include "common/yaml_util.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <map>
#include <sstream>

namespace stewart::yaml {

Ctx Ctx::child(const std::string& k) const {
  Ctx c{file, path(k), YAML::Node(), used};
  used->insert(c.key);
  if (!node.IsMap()) fail("expected a mapping with key '" + k + "'");
  const YAML::Node n = node[k];
  if (!n.IsDefined() || n.IsNull()) {
    Ctx where = *this;
    where.key = c.key;
    where.fail("missing required key");
  }
  c.node = n;
  return c;
}

Ctx Ctx::at(std::size_t i) const {
  return Ctx{file, key + "[" + std::to_string(i) + "]", node[i], used};
}

int Ctx::line() const {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

void Ctx::fail(const std::string& what) const {
  std::ostringstream os;
  os << file << ":";
  if (line() > 0) os << line() << ":";
  os << " " << (key.empty() ? "(top level)" : key) << ": " << what;
  throw ConfigError(os.str());
}

double Ctx::number() const {
  if (!node.IsScalar()) fail("expected a number");
  double v = 0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail("value must be finite, got '" + node.Scalar() + "'");
  return v;
}

std::string Ctx::string() const {
  if (!node.IsScalar()) fail("expected a string");
  return node.Scalar();
}

std::vector<double> Ctx::numbers(std::size_t expected) const {
  if (!node.IsSequence()) fail("expected a list of numbers");
  if (expected && node.size() != expected)
    fail("expected " + std::to_string(expected) + " numbers, got " + std::to_string(node.size()));
  std::vector<double> v;
  for (std::size_t i = 0; i < node.size(); ++i) v.push_back(at(i).number());
  return v;
}

Eigen::Vector3d Ctx::vec3() const {
  const auto v = numbers(3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

namespace {
Ctx parse(const std::string& text, const std::string& name) {
  try {
    return Ctx{name, "", YAML::Load(text), std::make_shared<std::set<std::string>>()};
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << name << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": YAML syntax error: " << e.msg;
    throw ConfigError(os.str());
  }
}
}  // namespace

namespace {

std::string where(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return file + ":" + (m.line >= 0 ? std::to_string(m.line + 1) + ":" : "");
}

void walkUnused(const Ctx& root, const YAML::Node& n, const std::string& at, const std::vector<std::string>& ignore,
                std::vector<std::string>& out) {
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) walkUnused(root, n[i], at + "[" + std::to_string(i) + "]", ignore, out);
    return;
  }
  if (!n.IsMap()) return;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string k = at.empty() ? it->first.Scalar() : at + "." + it->first.Scalar();
    bool ignored = false;
    for (const auto& p : ignore) ignored = ignored || k == p || k.rfind(p + ".", 0) == 0;
    if (ignored) continue;
    if (root.used->count(k) == 0) {
      out.push_back(where(root.file, it->first) + " " + k + ": unknown key, ignored — a typo, or a key of another "
                                                        "version? (see the documented configuration)");
      continue;
    }
    walkUnused(root, it->second, k, ignore, out);
  }
}

void walkDuplicates(const std::string& file, const YAML::Node& n, const std::string& at, std::vector<std::string>& out) {
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) walkDuplicates(file, n[i], at + "[" + std::to_string(i) + "]", out);
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> first_line;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string k = at.empty() ? it->first.Scalar() : at + "." + it->first.Scalar();
    const int line = it->first.Mark().line + 1;
    const auto [pos, fresh] = first_line.emplace(k, line);
    if (!fresh)
      out.push_back(where(file, it->first) + " " + k + ": given twice (also at line " + std::to_string(pos->second) +
                    "); the one at line " + std::to_string(pos->second) + " is used, this one is ignored — delete one");
    walkDuplicates(file, it->second, k, out);
  }
}

}  // namespace

std::vector<std::string> unusedKeys(const Ctx& root, const std::vector<std::string>& ignore) {
  std::vector<std::string> out;
  walkUnused(root, root.node, root.key, ignore, out);
  return out;
}

std::vector<std::string> duplicateKeys(const Ctx& root) {
  std::vector<std::string> out;
  walkDuplicates(root.file, root.node, root.key, out);
  return out;
}

namespace {
std::mutex& sinkMutex() {
  static std::mutex m;
  return m;
}
WarningSink& sinkRef() {
  static WarningSink s = [](const std::string& m) { std::cerr << "stewart: warning: " << m << "\n"; };
  return s;
}
}  // namespace

WarningSink setWarningSink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  WarningSink old = std::move(sinkRef());
  sinkRef() = std::move(sink);
  return old;
}

void warn(const std::string& message) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  if (sinkRef()) sinkRef()(message);
}

void warnKeys(const Ctx& root, const std::vector<std::string>& ignore) {
  for (const std::string& w : duplicateKeys(root)) warn(w);
  for (const std::string& w : unusedKeys(root, ignore)) warn(w);
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file (does it exist and is it readable?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Ctx loadFile(const std::string& path) {
  Ctx c = parse(readTextFile(path), path);
  if (!c.node.IsMap()) c.fail("expected a YAML mapping at the top level");
  return c;
}

Ctx loadString(const std::string& text, const std::string& name) {
  Ctx c = parse(text, name);
  if (!c.node.IsMap()) c.fail("expected a YAML mapping at the top level");
  return c;
}

}  // namespace stewart::yaml
