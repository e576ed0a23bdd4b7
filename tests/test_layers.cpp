// The layers of the source tree (ARCHITECTURE.md, "Layers"): a file includes only its own layer
// and the layers below it, so that, say, the scene checker never depends on the simulation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Each layer with the layers it may include (its own is always allowed).
const std::map<std::string, std::set<std::string>>& allowed() {
  static const std::set<std::string> solver = {"solver/base", "solver/model", "solver/scene",
                                               "solver/step", "solver/io"};
  static const std::map<std::string, std::set<std::string>> table = [] {
    std::map<std::string, std::set<std::string>> t;
    t["solver/base"] = {};
    t["solver/model"] = {"solver/base"};
    t["solver/scene"] = {"solver/base", "solver/model"};
    t["solver/step"] = {"solver/base", "solver/model", "solver/scene"};
    t["solver/io"] = {"solver/base", "solver/model", "solver/scene", "solver/step"};
    t["render"] = solver;
    t["app/run"] = solver;
    t["app/run"].insert("render");
    t["app/studies"] = t["app/run"];
    t["app/studies"].insert("app/run");
    t["app/interactive"] = t["app/run"];
    t["app/interactive"].insert("app/run");
    t["app/cli"] = t["app/studies"];
    t["app/cli"].insert({"app/studies", "app/interactive"});
    return t;
  }();
  return table;
}

// The layer of a path relative to the source root ("solver/step/simulation.hpp" is in
// "solver/step", "render/plots.hpp" in "render"); empty when it is in none.
std::string layerOf(const std::string& path) {
  for (const auto& [layer, below] : allowed())
    if (path.rfind(layer + "/", 0) == 0) return layer;
  return "";
}

}  // namespace

TEST(Layers, NoFileIncludesAboveItsLayer) {
  const fs::path root = RBCFLOW_SOURCE_DIR;
  const std::regex include(R"re(^\s*#\s*include\s+"((solver|render|app)/[^"]+)")re");
  std::size_t files = 0;
  std::vector<std::string> violations;
  for (const char* top : {"solver", "render", "app"})
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      const std::string rel = fs::relative(entry.path(), root).generic_string();
      const std::string from = layerOf(rel);
      ASSERT_FALSE(from.empty()) << rel << " lies in no layer: add its folder to the table";
      ++files;
      std::ifstream in(entry.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        std::smatch m;
        if (!std::regex_search(line, m, include)) continue;
        const std::string to = layerOf(m[1].str());
        if (to == from || allowed().at(from).count(to)) continue;
        violations.push_back(rel + ":" + std::to_string(n) + ": " + from + " includes " +
                             m[1].str() + (to.empty() ? " (in no layer)" : " (" + to + ")"));
      }
    }
  // Every source file of the three libraries was read (about 130 today).
  EXPECT_GT(files, 100u);
  for (const std::string& v : violations) ADD_FAILURE() << v;
}
