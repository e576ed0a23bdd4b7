#include "solver/scene/scene_write.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

#include "solver/scene/scene_params.hpp"

namespace rbcflow {

namespace {

// One written line before the comments are aligned.
struct Line {
  std::string assignment;  // "dx = 2.5e-05"
  std::string comment;     // "[m] initial particle spacing"
};

// Lines of one section under its `header` ("[domain]", "[[cells]]  # cells[0]"), comments
// aligned one column past the longest assignment.
void flushSection(std::string& out, const std::string& header, const std::vector<Line>& lines) {
  if (lines.empty()) return;
  std::size_t width = 0;
  for (const Line& l : lines) width = std::max(width, l.assignment.size());
  out += "\n" + header + "\n";
  for (const Line& l : lines)
    out +=
        l.assignment + std::string(width - l.assignment.size() + 2, ' ') + "# " + l.comment + "\n";
}

}  // namespace

// The table is grouped by section already; a new section starts whenever the prefix changes, and
// an array of tables is written as one [[block]] per element.
std::string writeSceneToml(const SceneSpec& s) {
  std::string out = "# Resolved rbcflow scene: every key, defaults filled in.\n";
  // The source file as a comment, on one line whatever its name holds.
  if (!s.source_file.empty()) {
    std::string name = s.source_file;
    std::replace_if(
        name.begin(), name.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    out += "# Read from " + name + "\n";
  }
  const std::vector<ParamInfo>& params = sceneParams();
  for (std::size_t begin = 0, end = 0; begin < params.size(); begin = end) {
    // The entries [begin, end) of one section.
    const std::string section = params[begin].section();
    while (end < params.size() && params[end].section() == section) ++end;
    const std::string array = params[begin].array();
    const std::size_t elements = paramElements(params[begin], s);

    // A key without meaning here is left out only when it holds its default, so that the text
    // always re-parses to the same spec.
    for (std::size_t i = 0; i < elements; ++i) {
      std::vector<Line> lines;
      for (std::size_t k = begin; k < end; ++k) {
        const ParamInfo& p = params[k];
        const std::string value = formatTomlValue(p.get(s, i));
        if (!paramApplies(p, s) && value == p.default_text) continue;
        lines.push_back({p.name() + " = " + value, "[" + p.unit + "] " + p.doc});
      }
      const std::string header =
          array.empty() ? "[" + section + "]"
                        : "[[" + array + "]]  # " + array + "[" + std::to_string(i) + "]";
      flushSection(out, header, lines);
    }
  }
  return out;
}

}  // namespace rbcflow
