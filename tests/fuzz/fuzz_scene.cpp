// libFuzzer target: a scene file and its --set overrides, parsed and checked as `rbcflow check`
// does. Input: the scene text, optionally followed by a line "--set" and one override per line.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string scene = input;
  std::vector<std::string> overrides;
  if (const std::size_t at = input.find("\n--set\n"); at != std::string::npos) {
    scene = input.substr(0, at);
    std::size_t begin = at + 7;
    while (begin <= input.size()) {
      std::size_t end = input.find('\n', begin);
      if (end == std::string::npos) end = input.size();
      overrides.push_back(input.substr(begin, end - begin));
      begin = end + 1;
    }
  }
  const rbcflow::ParseResult r = rbcflow::parseSceneString(scene, "fuzz.toml", overrides);
  if (r.spec) {
    for (const rbcflow::SceneError& e : rbcflow::checkScene(*r.spec)) (void)e.format();
    (void)rbcflow::derive(*r.spec);
  }
  return 0;
}
