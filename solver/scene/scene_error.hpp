// SceneError: one problem found in a scene, located by file, line, column and key path.
// Parsing and checking return a list of these; the library never prints them itself.
#pragma once

#include <string>

namespace rbcflow {

struct SceneError {
  std::string file;    // scene file, or "--set" for a command-line override
  int line = 0;        // 1-based; 0 when the value came from a default or from outside the file
  int column = 0;      // 1-based; meaningful only when line > 0
  std::string key;     // key path such as "domain.dx"; empty when the error is not about one key
  std::string reason;  // what is wrong, and what would be right

  // "file:line:column: key.path: reason"; the location part drops ":line:column" when line == 0
  // and the key part drops "key.path: " when key is empty.
  std::string format() const {
    std::string out = file;
    if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
    out += ": ";
    if (!key.empty()) out += key + ": ";
    out += reason;
    return out;
  }
};

}  // namespace rbcflow
