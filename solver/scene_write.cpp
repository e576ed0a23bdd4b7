#include "solver/scene_write.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

#include "solver/scene_params.hpp"

namespace rbcflow {

namespace {

// One written line before the comments are aligned.
struct Line {
  std::string assignment;  // "dx = 2.5e-05"
  std::string comment;     // "[m] initial particle spacing"
};

// Lines of one section, comments aligned one column past the longest assignment.
void flushSection(std::string& out, const std::string& section, const std::vector<Line>& lines) {
  if (lines.empty()) return;
  std::size_t width = 0;
  for (const Line& l : lines) width = std::max(width, l.assignment.size());
  out += "\n[" + section + "]\n";
  for (const Line& l : lines)
    out +=
        l.assignment + std::string(width - l.assignment.size() + 2, ' ') + "# " + l.comment + "\n";
}

}  // namespace

// The table is grouped by section already; a new section starts whenever the prefix changes.
std::string writeSceneToml(const SceneSpec& s) {
  std::string out = "# Resolved rbcflow scene: every key, defaults filled in.\n";
  // The source file as a comment, on one line whatever its name holds.
  if (!s.source_file.empty()) {
    std::string name = s.source_file;
    std::replace_if(
        name.begin(), name.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    out += "# Read from " + name + "\n";
  }
  std::string section;
  std::vector<Line> lines;
  for (const ParamInfo& p : sceneParams()) {
    if (p.section() != section) {
      flushSection(out, section, lines);
      section = p.section();
      lines.clear();
    }
    if (!paramApplies(p, s)) continue;
    lines.push_back({p.name() + " = " + formatTomlValue(p.get(s, 0)), "[" + p.unit + "] " + p.doc});
  }
  flushSection(out, section, lines);
  return out;
}

}  // namespace rbcflow
