#include "app/studies/study.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "solver/base/file_io.hpp"
#include "solver/base/toml_guard.hpp"

namespace rbcflow {

namespace {

SceneError errorAt(const std::string& file, const toml::node* n, const std::string& key,
                   const std::string& reason) {
  SceneError e;
  e.file = file;
  e.key = key;
  e.reason = reason;
  if (n) {
    e.line = static_cast<int>(n->source().begin.line);
    e.column = static_cast<int>(n->source().begin.column);
  }
  return e;
}

// The same, located at the key itself (for an unknown key).
SceneError errorAtKey(const std::string& file, const toml::key& k, const std::string& key,
                      const std::string& reason) {
  SceneError e = errorAt(file, nullptr, key, reason);
  e.line = static_cast<int>(k.source().begin.line);
  e.column = static_cast<int>(k.source().begin.column);
  return e;
}

bool validName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return s != "." && s != "..";
}

}  // namespace

const std::vector<std::string>& findingsSections() {
  static const std::vector<std::string> s = {"validation", "3.2", "3.3", "3.4-leading",
                                             "3.4-trailing", "3.5-leading", "3.5-trailing", "3.6"};
  return s;
}

bool isFindingsSection(const std::string& s) {
  const auto& all = findingsSections();
  return std::find(all.begin(), all.end(), s) != all.end();
}

std::string findingsSectionList() {
  std::string list;
  for (const std::string& s : findingsSections()) list += (list.empty() ? "\"" : ", \"") + s + "\"";
  return list;
}

StudyResult parseStudyFile(const std::string& path) {
  StudyResult r;
  toml::table t;
  std::string text, error;
  if (!readTextFile(path, kMaxTextFileBytes, text, error)) {
    SceneError err;
    err.file = path;
    err.reason = "cannot read the study file: " + error;
    r.errors.push_back(err);
    return r;
  }
  if (const auto deep = tomlNestingProblem(text)) {
    r.errors.push_back({path, deep->line, deep->column, "", deep->reason});
    return r;
  }
  try {
    t = toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    SceneError err;
    err.file = path;
    err.line = static_cast<int>(e.source().begin.line);
    err.column = static_cast<int>(e.source().begin.column);
    err.reason = std::string(e.description());
    r.errors.push_back(err);
    return r;
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& scene) { return (dir / scene).lexically_normal().string(); };

  // Top-level keys.
  std::string default_scene;
  std::vector<std::string> default_overrides;
  int default_replicas = 1;
  // A replica count: a whole number from 1 to kMaxReplicas.
  auto replicasOf = [&](const toml::node& n, const std::string& key, int& out) {
    const auto k = n.value<std::int64_t>();
    if (n.is_integer() && k && *k >= 1 && *k <= kMaxReplicas) out = int(*k);
    else r.errors.push_back(errorAt(path, &n, key, "expected a whole number of replicas from 1 to " +
                                                       std::to_string(kMaxReplicas)));
  };
  // A `set` array: scene-key overrides "key.path=value".
  auto overridesOf = [&](const toml::node& n, const std::string& key, std::vector<std::string>& out) {
    const toml::array* a = n.as_array();
    bool ok = a != nullptr;
    if (a)
      for (const auto& item : *a) {
        if (auto s = item.value<std::string>()) out.push_back(*s);
        else ok = false;
      }
    if (!ok) r.errors.push_back(errorAt(path, &n, key, "expected an array of strings \"key.path=value\""));
  };
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key == "title") {
      if (auto s = v.value<std::string>()) r.study.title = *s;
      else r.errors.push_back(errorAt(path, &v, key, "expected a string"));
    } else if (key == "scene") {
      if (auto s = v.value<std::string>()) default_scene = resolve(*s);
      else r.errors.push_back(errorAt(path, &v, key, "expected a string (a scene file)"));
    } else if (key == "findings") {
      const auto s = v.value<std::string>();
      if (s && isFindingsSection(*s)) r.study.findings = *s;
      else r.errors.push_back(errorAt(path, &v, key, "expected one of " + findingsSectionList()));
    } else if (key == "replicas") {
      replicasOf(v, key, default_replicas);
    } else if (key == "set") {
      overridesOf(v, key, default_overrides);
    } else if (key != "variation") {
      r.errors.push_back(errorAtKey(path, k, key, "unknown key; a study has title, scene, "
                                                   "findings, replicas, set and [[variation]] blocks"));
    }
  }

  // The variations.
  const toml::array* vars = t["variation"].as_array();
  if (!vars || vars->empty()) {
    r.errors.push_back(errorAt(path, t.get("variation"), "variation",
                               "a study needs at least one [[variation]] block"));
    return r;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < vars->size(); ++i) {
    const std::string base = "variation[" + std::to_string(i) + "]";
    const toml::table* vt = (*vars)[i].as_table();
    if (!vt) {
      r.errors.push_back(errorAt(path, &(*vars)[i], base, "expected a [[variation]] table"));
      continue;
    }
    Variation v;
    v.scene = default_scene;
    v.replicas = default_replicas;
    v.overrides = default_overrides;  // the study's, before the variation's own
    for (const auto& [k, node] : *vt) {
      const std::string key = base + "." + std::string(k.str());
      if (k.str() == "name") {
        if (auto s = node.value<std::string>(); s && validName(*s)) v.name = *s;
        else r.errors.push_back(errorAt(path, &node, key, "expected a name of letters, digits, "
                                                           "'_', '-' or '.'"));
      } else if (k.str() == "scene") {
        if (auto s = node.value<std::string>()) v.scene = resolve(*s);
        else r.errors.push_back(errorAt(path, &node, key, "expected a string (a scene file)"));
      } else if (k.str() == "set") {
        overridesOf(node, key, v.overrides);
      } else if (k.str() == "replicas") {
        replicasOf(node, key, v.replicas);
      } else {
        r.errors.push_back(errorAtKey(path, k, key, "unknown key; a variation has name, scene, "
                                                         "set and replicas"));
      }
    }
    if (v.name.empty()) r.errors.push_back(errorAt(path, vt, base + ".name", "missing required key"));
    else if (!names.insert(v.name).second)
      r.errors.push_back(errorAt(path, vt, base + ".name", "duplicate name '" + v.name + "'"));
    if (v.scene.empty())
      r.errors.push_back(errorAt(path, vt, base + ".scene",
                                 "no scene: give scene at the top of the study or in the variation"));
    r.study.variations.push_back(std::move(v));
  }
  return r;
}

}  // namespace rbcflow
